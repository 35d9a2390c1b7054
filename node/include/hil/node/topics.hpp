// The run's topics, typed: each pairs its name (dds/topics.hpp) with its IDL type and its
// delivery, once. Nodes declare ports by these types (ports.hpp), never by name and type.
#pragma once

#include "CanFramesPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "NodeStatePubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "RunEventPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/dds/dds.hpp"
#include "hil/dds/topics.hpp"

namespace hil::node::topic {

template <class PubSubT, const char* const& Name, dds::Delivery D = dds::Delivery::kEverySample>
struct Topic {
  using PubSub = PubSubT;
  using Msg = typename PubSubT::type;
  static constexpr const char* const& name = Name;
  static constexpr dds::Delivery delivery = D;
};

inline constexpr const char* kVehicleStateName = dds::topics::kVehicleState;
inline constexpr const char* kStateMeasurementName = dds::topics::kStateMeasurement;
inline constexpr const char* kRotorCommandName = dds::topics::kRotorCommand;
inline constexpr const char* kEscTelemetryName = dds::topics::kEscTelemetry;
inline constexpr const char* kControllerStatusName = dds::topics::kControllerStatus;
inline constexpr const char* kRunEventName = dds::topics::kRunEvent;
inline constexpr const char* kCanFramesName = dds::topics::kCanFrames;
inline constexpr const char* kNodeStateName = dds::topics::kNodeState;

using VehicleState = Topic<msg::VehicleStatePubSubType, kVehicleStateName>;
using StateMeasurement = Topic<msg::StateMeasurementPubSubType, kStateMeasurementName>;
using RotorCommand = Topic<msg::RotorCommandPubSubType, kRotorCommandName>;
using EscTelemetry = Topic<msg::EscTelemetryPubSubType, kEscTelemetryName>;
using ControllerStatus = Topic<msg::ControllerStatusPubSubType, kControllerStatusName>;
using RunEvent = Topic<msg::RunEventPubSubType, kRunEventName>;
using CanFrames = Topic<msg::CanFrameBatchPubSubType, kCanFramesName>;
using NodeState = Topic<msg::NodeStatePubSubType, kNodeStateName, dds::Delivery::kState>;

}  // namespace hil::node::topic
