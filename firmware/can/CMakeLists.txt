# firmware/can/: the controller wired to the CAN link, and the bench simulator executable.
