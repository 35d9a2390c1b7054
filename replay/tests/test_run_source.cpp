// open_run and apply_sets (run_source.hpp) on logs written here, in process.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "hil/config/airframe_file.hpp"
#include "../../tests/scratch_dir.hpp"
#include "hil/config/run_config.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "hil/replay/run_source.hpp"

namespace hil::replay {
namespace {

namespace fs = std::filesystem;

class RunSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hil_run_source_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    config::RunConfig rc;
    rc.airframe_path = "/somewhere/tilt-hex.yaml";
    rc.seed = 3;
    rc.drill = "tilt-hex-rotor1";
    config::Fault f;
    f.t_s = 5;
    f.kind = config::FaultKind::kRotorFail;
    f.rotors = {1};
    rc.faults.push_back(f);
    config::save_run_config(rc, (dir_ / "config.yaml").string());
    config_text_ = hil::test::read_text((dir_ / "config.yaml").string());
    airframe_text_ = hil::test::read_text(std::string(HIL_SOURCE_DIR) + "/airframes/tilt-hex.yaml");
    drill_text_ = hil::test::read_text(std::string(HIL_SOURCE_DIR) + "/drills/tilt-hex-rotor1.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A log in the run directory carrying the given attachments; `minor` 0 makes it 1.0-like
  // (no attachments were possible then).
  std::string write_log(const std::map<std::string, std::string>& attachments) {
    const std::string path = (dir_ / "run.hlog").string();
    logs::WriterConfig wc;
    wc.background_flush = false;
    wc.fsync_on_close = false;
    logs::RunLogWriter w(wc);
    w.open(path, "test", logs::OpenMode::kOverwrite);
    for (const auto& [name, content] : attachments) w.attach(name, content);
    w.close();
    return path;
  }
  std::map<std::string, std::string> all() const {
    return {{"config.yaml", config_text_}, {"airframe.yaml", airframe_text_}, {"drill.yaml", drill_text_}, {"version", "hil 0"}};
  }

  fs::path dir_;
  std::string config_text_, airframe_text_, drill_text_;
};

TEST_F(RunSourceTest, OpensARunDirectoryOrTheLogItselfWithItsAttachments) {
  const std::string log = write_log(all());
  for (const std::string& run : {dir_.string(), log}) {
    RunSource src;
    std::string error;
    ASSERT_TRUE(open_run(run, src, error)) << error;
    EXPECT_EQ(src.log_path, log);
    EXPECT_EQ(src.attached.size(), 4u);
    EXPECT_EQ(src.attached.at("config.yaml"), config_text_);
    EXPECT_EQ(src.attached.at("airframe.yaml"), airframe_text_);
    EXPECT_EQ(src.missing, "");
  }
}

TEST_F(RunSourceTest, SaysWhatIsMissing) {
  write_log({{"config.yaml", config_text_}, {"airframe.yaml", airframe_text_}});  // a drill without drill.yaml
  RunSource src;
  std::string error;
  ASSERT_TRUE(open_run(dir_.string(), src, error)) << error;
  EXPECT_EQ(src.missing, "log without the drill file (drill.yaml): it plays, but cannot be re-run");

  write_log({});
  ASSERT_TRUE(open_run(dir_.string(), src, error)) << error;
  EXPECT_EQ(src.missing,
            "log without the run configuration (config.yaml) and the airframe (airframe.yaml): it plays, but cannot be "
            "re-run or node-replayed");
}

TEST_F(RunSourceTest, RefusesWhatIsNoRunNamingThePath) {
  RunSource src;
  std::string error;
  EXPECT_FALSE(open_run((dir_ / "nope").string(), src, error));
  EXPECT_NE(error.find("nope': no such run directory or run log"), std::string::npos) << error;
  EXPECT_FALSE(open_run(dir_.string(), src, error));  // no run.hlog yet
  EXPECT_NE(error.find("without a run log (run.hlog)"), std::string::npos) << error;
  std::ofstream((dir_ / "text.hlog").string()) << "not a log at all";
  EXPECT_FALSE(open_run((dir_ / "text.hlog").string(), src, error));
  EXPECT_NE(error.find("text.hlog"), std::string::npos) << error;
  EXPECT_NE(error.find("not a run log"), std::string::npos) << error;
}

TEST_F(RunSourceTest, SetsChangeTheDocumentsAndTheyStillLoad) {
  write_log(all());
  RunSource src;
  std::string error;
  ASSERT_TRUE(open_run(dir_.string(), src, error)) << error;
  ASSERT_TRUE(apply_sets({"config.seed=42", "config.faults.0.at_s=7.5", "airframe.controller.k_p=6", "airframe.mass_kg=2.0",
                          "airframe.failsafe.stop_opposite=never", "drill.duration_s=8"},
                         src, error))
      << error;
  const fs::path cfg = dir_ / "changed.yaml";
  std::ofstream(cfg.string()) << src.attached.at("config.yaml");
  const config::RunConfig rc = config::load_run_config(cfg.string());
  EXPECT_EQ(rc.seed, 42u);
  ASSERT_EQ(rc.faults.size(), 1u);
  EXPECT_EQ(rc.faults[0].t_s, 7.5);
  EXPECT_EQ(rc.airframe_path, "/somewhere/tilt-hex.yaml");  // untouched
  const config::AirframeFile af = config::load_airframe_text(src.attached.at("airframe.yaml"), "changed");
  EXPECT_EQ(af.airframe.mass_kg, 2.0);
  EXPECT_EQ(af.controller.gains.k_p, Eigen::Vector3d::Constant(6.0));
  EXPECT_EQ(af.failsafe.stop_opposite, core::StopOpposite::kNever);
  EXPECT_NE(src.attached.at("drill.yaml").find("duration_s: 8"), std::string::npos) << src.attached.at("drill.yaml");
}

TEST_F(RunSourceTest, SetErrorsNameTheKeyAndTheValue) {
  write_log({{"config.yaml", config_text_}, {"airframe.yaml", airframe_text_}});
  RunSource src;
  std::string error;
  ASSERT_TRUE(open_run(dir_.string(), src, error)) << error;
  const std::string before = src.attached.at("config.yaml");
  struct Case {
    std::string set;
    std::vector<std::string> expect;  // pieces of the message
  };
  const std::vector<Case> cases = {
      {"config.seed", {"--set 'config.seed': expected KEY=VALUE"}},
      {"seed=3", {"--set seed=3", "must start with config., airframe. or drill."}},
      {"config.seed=-4",
       {"--set config.seed=-4: the changed config.yaml does not load: config.yaml:", "field 'seed'", "whole number >= 0"}},
      {"config.sed=4", {"--set config.sed=4", "config.yaml does not load", "sed"}},
      {"config.faults.3.at_s=1", {"--set config.faults.3.at_s=1", "index 3 is past the end of a list of 1"}},
      {"config.seed.x=1", {"--set config.seed.x=1", "'seed' is a value, not a section"}},
      {"airframe.controller.k_p=-1", {"--set airframe.controller.k_p=-1", "airframe.yaml does not load", "k_p"}},
      {"airframe.mass_kg=heavy", {"--set airframe.mass_kg=heavy", "mass_kg", "heavy"}},
      {"drill.duration_s=5", {"--set drill.duration_s=5", "the log carries no drill.yaml"}},
  };
  for (const Case& c : cases) {
    EXPECT_FALSE(apply_sets({c.set}, src, error)) << c.set;
    EXPECT_EQ(error.find("hil_replay_"), std::string::npos) << "names a temporary file: " << error;
    for (const std::string& piece : c.expect) EXPECT_NE(error.find(piece), std::string::npos) << c.set << ": " << error;
  }
  EXPECT_EQ(src.attached.at("config.yaml"), before);  // a refused set changes nothing
}

}  // namespace
}  // namespace hil::replay
