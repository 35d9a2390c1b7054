# hardware/: the emulated hardware the flight side talks to, as a bench would have it.
#   virtual_esc/  DroneCAN ESCs with their motors (one hil-virtual-esc process per rotor)
add_subdirectory(virtual_esc)
