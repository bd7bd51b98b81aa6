# drivers/input/: the operator's joystick through Linux evdev.
