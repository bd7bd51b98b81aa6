# drivers/udp/: the position datagram from the tracking computer, receiver and sender.
