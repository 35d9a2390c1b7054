// A controller that writes a topic it does not own (tests/test_controller.cpp): it runs the
// controller given as its arguments (e.g. hil-controller --run-config RUN/config.yaml) and,
// beside it, a participant of the same name, `controller`, with a writer of the plant's
// hil/vehicle_state. Fast DDS and the generated types only, as a user's controller would be.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <iostream>
#include <string>

#include "VehicleStatePubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;

namespace {
volatile sig_atomic_t g_signal = 0;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: intruding_controller CONTROLLER [ARGS...]\n";
    return 2;
  }
  const pid_t child = fork();
  if (child == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // none left behind if this process is killed
    execv(argv[1], argv + 1);
    std::cerr << "intruding_controller: cannot start " << argv[1] << "\n";
    _exit(127);
  }
  struct sigaction sa {};  // no SA_RESTART: the signal interrupts waitpid, which passes it on
  sa.sa_handler = [](int s) { g_signal = s; };
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();  // FASTRTPS_DEFAULT_PROFILES_FILE (loopback), before the default QoS is read
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name("controller");
  const char* domain = std::getenv("HIL_DDS_DOMAIN");
  fdds::DomainParticipant* p = factory->create_participant(domain != nullptr ? std::atoi(domain) : 0, qos);
  if (p == nullptr) return 2;
  fdds::TypeSupport type(new hil::msg::VehicleStatePubSubType());
  type.register_type(p);
  fdds::Topic* topic = p->create_topic("hil/vehicle_state", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(topic, wq);
  std::cout << "intruding_controller: writer of hil/vehicle_state up" << std::endl;
  int status = 0;
  while (waitpid(child, &status, 0) < 0) {
    if (g_signal != 0) kill(child, g_signal);
  }
  p->delete_contained_entities();
  factory->delete_participant(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
