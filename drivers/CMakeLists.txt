# drivers/: Linux implementations of hal/ (SocketCAN, coil-driver protocol, UDP position source, evdev joystick).
