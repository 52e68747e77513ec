# The qemu VM harness for kernel buses (real SocketCAN, 16550 UARTs, FTDI USB serial): see tests/vm/README.
