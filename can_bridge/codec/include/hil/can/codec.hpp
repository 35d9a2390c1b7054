// DroneCAN (UAVCAN v0) codec for classic CAN: everything in one include.
//   frame.hpp       Frame, CAN id and tail byte layout
//   crc.hpp         transfer CRC (CRC-16-CCITT-FALSE), DSDL signatures (CRC-64-WE)
//   bits.hpp        bit packing, saturation, float16
//   dsdl_types.hpp  the message/service structs with encode()/decode()
//   transmit.hpp    transfer -> frames
//   receiver.hpp    frames -> transfers, with drop counters
//   bus_load.hpp    worst-case bits per frame, bus load
//   priorities.hpp  the transfer priorities the product sends with
#pragma once

#include "hil/can/bits.hpp"
#include "hil/can/bus_load.hpp"
#include "hil/can/crc.hpp"
#include "hil/can/dsdl_types.hpp"
#include "hil/can/frame.hpp"
#include "hil/can/priorities.hpp"
#include "hil/can/receiver.hpp"
#include "hil/can/transmit.hpp"
