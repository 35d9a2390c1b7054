// A controller of the user's own (docs/controller.md): its command as given on the command
// line or in a drill or campaign file, checked before anything starts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "hil/config/airframe_file.hpp"
#include "hil/config/campaign_file.hpp"
#include "hil/config/controller_command.hpp"
#include "hil/config/drill_file.hpp"
#include "hil/config/run_config.hpp"
#include "config_test_util.hpp"

using namespace hil::config;
namespace fs = std::filesystem;

namespace {

const std::string kAirframes = std::string(HIL_SOURCE_DIR) + "/airframes";

}  // namespace

TEST(ControllerCommand, SplitsAsAShellSplitsASimpleCommand) {
  const std::vector<std::string> w = split_command(R"(  ./ctl 'a b' "c \"d\"" e\ f "" x)", "--controller");
  EXPECT_EQ(w, (std::vector<std::string>{"./ctl", "a b", "c \"d\"", "e f", "", "x"}));
  EXPECT_EQ(split_command("/bin/echo", "x"), std::vector<std::string>{"/bin/echo"});
}

TEST(ControllerCommand, AnEmptyCommandOrAnOpenQuoteNamesTheOptionAndTheValue) {
  EXPECT_EQ(error_of([] { split_command("  ", "--controller"); }),
            "--controller: empty command (give the controller's executable and its arguments)");
  EXPECT_EQ(error_of([] { split_command("./ctl 'a b", "--controller"); }), "--controller: './ctl 'a b': a ' quote is not closed");
}

TEST(ControllerCommand, TheProgramIsMadeAbsoluteAndMustBeAnExecutableFile) {
  const Scratch s;
  const std::string script = s.write("my ctl", "#!/bin/sh\nexit 0\n");
  fs::permissions(script, fs::perms::owner_all);
  EXPECT_EQ(resolve_controller_command("'./my ctl' --gains 'g 1.txt'", s.dir.string(), "--controller"),
            "'" + script + "' --gains 'g 1.txt'");
  // A bare name from $PATH (coreutils' env is in /usr/bin on every Debian).
  const std::string env = resolve_controller_command("env -i", "/", "--controller");
  EXPECT_EQ(env.substr(env.size() - 7), "/env -i");
  EXPECT_TRUE(fs::path(env.substr(0, env.size() - 3)).is_absolute()) << env;
  const std::string not_executable = s.write("data.txt", "x");
  EXPECT_EQ(error_of([&] { resolve_controller_command("./data.txt", s.dir.string(), "--controller"); }),
            "--controller: './data.txt': " + not_executable + " is no executable file");
  EXPECT_EQ(error_of([] { resolve_controller_command("no-such-hil-controller-x", "/", "--controller"); }),
            "--controller: 'no-such-hil-controller-x': no executable 'no-such-hil-controller-x' in $PATH");
}

TEST(ControllerCommand, PlaceholdersTakeTheRunsValues) {
  const auto w = expand_placeholders({"/c", "--run-config", "{run_config}", "--out={run_dir}/o", "-d{domain}"}, "/r/config.yaml",
                                     "/r", 17);
  EXPECT_EQ(w, (std::vector<std::string>{"/c", "--run-config", "/r/config.yaml", "--out=/r/o", "-d17"}));
}

TEST(ControllerCommand, ADrillFileNamesItsController) {
  const Scratch s;
  const std::string drill = "airframe: tilt-hex\nwiring: sil\n";
  const DrillFile a = load_drill_file(s.write("a.yaml", drill + "controller: /bin/true --x\n"), kAirframes);
  EXPECT_EQ(a.controller.command, "/bin/true --x");
  EXPECT_EQ(a.controller.version, "");
  const DrillFile b =
      load_drill_file(s.write("b.yaml", drill + "controller: {command: \"/bin/true\", version: \"1.4.2\"}\n"), kAirframes);
  EXPECT_EQ(b.controller.command, "/bin/true");
  EXPECT_EQ(b.controller.version, "1.4.2");
  EXPECT_FALSE(load_drill_file(s.write("c.yaml", drill), kAirframes).controller.given());
}

TEST(ControllerCommand, ABadControllerInAFileNamesTheFileLineFieldAndValue) {
  const Scratch s;
  const std::string drill = "airframe: tilt-hex\nwiring: sil\n";
  const std::string missing = s.write("m.yaml", drill + "controller: ./no-such-ctl --fast\n");
  EXPECT_EQ(error_of([&] { load_drill_file(missing, kAirframes); }),
            missing + ":3: field 'controller': './no-such-ctl --fast': " + (s.dir / "no-such-ctl").string() +
                " is no executable file (docs/controller.md)");
  const std::string key = s.write("k.yaml", drill + "controller: {cmd: /bin/true}\n");
  EXPECT_NE(error_of([&] { load_drill_file(key, kAirframes); }).find(key + ":3: field 'controller.cmd': unknown key"),
            std::string::npos);
  const std::string campaign = s.write("c.yaml", "airframes: [tilt-hex]\ncontroller:\n  command: \"'/bin/tr\"\n");
  EXPECT_EQ(error_of([&] { load_campaign_file(campaign, kAirframes); }),
            campaign + ":3: field 'controller.command': ''/bin/tr': a ' quote is not closed (docs/controller.md)");
}

TEST(ControllerCommand, TheRunConfigurationKeepsItAndOmitsItForOurs) {
  const Scratch s;
  RunConfig c;
  c.airframe_path = "/a.yaml";
  c.run_dir = "/tmp/r";
  const std::string ours = (s.dir / "ours.yaml").string();
  save_run_config(c, ours);
  std::ifstream in(ours);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text.find("controller_"), std::string::npos);  // the logs of our controller's runs unchanged
  c.controller_command = "'/opt/my ctl' -q";
  c.controller_version = "2.0";
  const std::string theirs = (s.dir / "theirs.yaml").string();
  save_run_config(c, theirs);
  const RunConfig back = load_run_config(theirs);
  EXPECT_EQ(back.controller_command, "'/opt/my ctl' -q");
  EXPECT_EQ(back.controller_version, "2.0");
}
