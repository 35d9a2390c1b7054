// The live view in a real browser (headless Chromium through chromedriver, tests/webdriver.hpp)
// against the real `hil`: a SIL drill watched live (simulated time advancing, the drill's fault
// in the timeline, the verdict of its report at the end), a recorded run played, paused and
// sought (the shown position against `hil log export` of the same log), and a port in use.
// HIL_VIEW_SHOTS=DIR keeps a screenshot of each page in DIR.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "test_util.hpp"
#include "scratch_dir.hpp"
#include "webdriver.hpp"
#include "required.hpp"

namespace hil::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const fs::path& scratch() { return scratch_dir("hil-test-view"); }

// `hil ARGS` in the background, its stdout and stderr into `out`.
class Background {
 public:
  Background(const std::string& args, fs::path out) : out_(std::move(out)) {
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);  // a test that dies takes its server along
      const int fd = open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execl("/bin/sh", "sh", "-c", (std::string("exec ") + HIL_BINARY + " " + args).c_str(), nullptr);
      _exit(127);
    }
  }
  ~Background() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // The URL it printed ("view: http://127.0.0.1:N/" or, for hil view, the URL alone); "" after `timeout`.
  std::string url(std::chrono::milliseconds timeout) const {
    const std::regex re("http://127\\.0\\.0\\.1:[0-9]+/");
    for (auto end = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < end;) {
      std::smatch m;
      const std::string text = hil::test::read_text(out_);
      if (std::regex_search(text, m, re)) return m.str();
      std::this_thread::sleep_for(50ms);
    }
    return "";
  }
  // Ctrl-C, then its exit status (-1 if it did not end within `timeout`).
  int interrupt(std::chrono::milliseconds timeout) {
    kill(pid_, SIGINT);
    for (auto end = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < end;) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(50ms);
    }
    return -1;
  }
  std::string output() const { return hil::test::read_text(out_); }

 private:
  fs::path out_;
  pid_t pid_ = -1;
  bool exited_ = false;
};

std::uint16_t port_of(const std::string& url) {
  return static_cast<std::uint16_t>(std::stoi(url.substr(std::string("http://127.0.0.1:").size())));
}

void keep_screenshot(WebDriver& wd, const std::string& name) {
  const fs::path shot = scratch() / (name + ".png");
  wd.screenshot_png(shot);
  const std::string head = hil::test::read_text(shot).substr(0, 8);
  EXPECT_EQ(head, std::string("\x89PNG\r\n\x1a\n", 8));
  if (const char* dir = std::getenv("HIL_VIEW_SHOTS"); dir != nullptr && *dir != '\0')
    fs::copy_file(shot, fs::path(dir) / (name + ".png"), fs::copy_options::overwrite_existing);
}

double shown_time(WebDriver& wd) { return std::stod(wd.execute("return document.querySelector('#sim-time').dataset.t || '0';").get<std::string>()); }

TEST(View, ALiveSilDrillShowsTimeAdvancingTheFaultAndTheReportsVerdict) {
  std::string why;
  if (!WebDriver::available(why)) HIL_SKIP_UNLESS_REQUIRED("HIL_BROWSER_REQUIRED", why);
  WebDriver wd(scratch());  // first: the browser is up before the run starts
  const fs::path run = fresh_dir("hil-test-view", "live");
  Background hil("drill tilt-hex-rotor1 --sil --view 0 --quiet --run-dir '" + run.string() + "'", scratch() / "live.out");
  const std::string url = hil.url(20s);
  ASSERT_FALSE(url.empty()) << hil.output();
  wd.navigate(url);
  // The page notes what it shows every 20 ms, so a fast lockstep run is still seen in flight.
  wd.execute(
      "window.__seen = []; setInterval(() => window.__seen.push([document.querySelector('#state').dataset.state,"
      " +(document.querySelector('#sim-time').dataset.t || 0)]), 20);");
  ASSERT_TRUE(wd.wait_until("document.querySelector('#verdict').dataset.verdict !== ''", 120s)) << hil.output();

  // Simulated time advanced while the run flew: several different times, never backwards.
  const nlohmann::json seen = wd.execute("return window.__seen;");
  std::vector<double> flying;
  for (const auto& s : seen)
    if (s[0] == "flying") flying.push_back(s[1].get<double>());
  std::set<double> distinct(flying.begin(), flying.end());
  EXPECT_GE(distinct.size(), 3u) << seen.dump();
  EXPECT_TRUE(std::is_sorted(flying.begin(), flying.end())) << seen.dump();

  // The drill file's fault (rotor 1 fails at 5 s) in the timeline at its time.
  ASSERT_TRUE(wd.wait_until(
      "[...document.querySelectorAll('#events .event')].some(e => e.textContent.includes('rotor_fail rotor 1') &&"
      " Math.abs(+e.dataset.t - 5.0) < 1e-6)",
      10s));
  // The verdict is the one the drill's report.json holds; the run's end time is the drill's 20 s.
  const nlohmann::json report = nlohmann::json::parse(hil::test::read_text(run / "report.json"));
  EXPECT_EQ(wd.execute("return document.querySelector('#verdict').dataset.verdict;"), report["verdict"]);
  EXPECT_EQ(report["verdict"], "recovered");
  EXPECT_TRUE(wd.wait_until("document.querySelector('#state').dataset.state === 'ended'", 10s));
  EXPECT_TRUE(wd.wait_until("document.querySelector('#report').dataset.loaded === 'true'", 10s));
  EXPECT_NEAR(shown_time(wd), 20.0, 0.021);
  keep_screenshot(wd, "view-live");
  EXPECT_EQ(nlohmann::json(wd.console_errors()), nlohmann::json::array());

  // /api/status says the same to a script.
  const HttpResponse status = http_get(port_of(url), "/api/status");
  ASSERT_EQ(status.status, 200);
  const nlohmann::json s = nlohmann::json::parse(status.body);
  EXPECT_EQ(s["state"], "ended");
  EXPECT_EQ(s["verdict"], report["verdict"]);
  EXPECT_EQ(s["mode"], "live");
  EXPECT_EQ(s["frames_evicted"], 0);
  // The page stays up after the run until Ctrl-C; the exit status is the drill's.
  EXPECT_EQ(hil.interrupt(15s), 0) << hil.output();
}

TEST(View, ARecordedRunPlaysPausesAndSeeksToWhatTheLogHolds) {
  std::string why;
  if (!WebDriver::available(why)) HIL_SKIP_UNLESS_REQUIRED("HIL_BROWSER_REQUIRED", why);
  const fs::path run = fresh_dir("hil-test-view", "recorded");
  const Result fly = run_hil("fly tilt-hex --to 0.5,0,1 --duration 3 --quiet --run-dir '" + run.string() + "'");
  ASSERT_EQ(fly.exit_code, 0) << fly.out;
  const fs::path csv = scratch() / "state.csv";
  const Result exported =
      run_hil("log export '" + (run / "run.hlog").string() + "' --topic hil/vehicle_state --csv --out '" + csv.string() + "'");
  ASSERT_EQ(exported.exit_code, 0) << exported.out;

  WebDriver wd(scratch());
  Background view("view '" + run.string() + "' --port 0", scratch() / "recorded.out");
  const std::string url = view.url(20s);
  ASSERT_FALSE(url.empty()) << view.output();
  wd.navigate(url);
  const int frames = nlohmann::json::parse(http_get(port_of(url), "/api/status").body)["frames"];
  EXPECT_EQ(frames, 151);  // 3 s at 20 ms, both ends
  ASSERT_TRUE(wd.wait_until("window.hilView && window.hilView.ready && +document.querySelector('#frames-count').dataset.n === " +
                                std::to_string(frames),
                            30s));
  EXPECT_EQ(wd.execute("return document.querySelector('#state').dataset.state;"), "ended");

  // Seek with the slider, as a user drags it.
  wd.execute(
      "const s = document.querySelector('#seek'); s.value = '1.5'; s.dispatchEvent(new Event('input', {bubbles: true}));");
  ASSERT_TRUE(wd.wait_until("Math.abs(+document.querySelector('#sim-time').dataset.t - 1.5) < 0.011", 5s));
  // The position shown is the plant's state at 1.5 s in the log, as `hil log export` reads it.
  std::istringstream rows(hil::test::read_text(csv));
  std::string header, line;
  std::getline(rows, header);
  std::vector<std::string> names;
  for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  const auto col = [&](const std::string& n) { return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin()); };
  ASSERT_LT(col("p_W_m_z"), names.size()) << header;
  std::vector<double> p_csv;
  while (std::getline(rows, line)) {
    std::vector<std::string> cells;
    for (std::stringstream c(line); std::getline(c, header, ',');) cells.push_back(header);
    if (cells.size() != names.size() || std::stoll(cells[col("source_time_ns")]) != 1'500'000'000) continue;
    p_csv = {std::stod(cells[col("p_W_m_x")]), std::stod(cells[col("p_W_m_y")]), std::stod(cells[col("p_W_m_z")])};
  }
  ASSERT_EQ(p_csv.size(), 3u) << "no state at 1.5 s in " << csv;
  const std::string shown = wd.execute("return document.querySelector('#readout-table').dataset.p;");
  std::vector<double> p_shown;
  for (std::stringstream c(shown); std::getline(c, line, ',');) p_shown.push_back(std::stod(line));
  ASSERT_EQ(p_shown.size(), 3u) << shown;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p_shown[i], p_csv[i], 1e-5 * (1.0 + std::abs(p_csv[i]))) << "axis " << i;
  EXPECT_GT(p_csv[0], 0.05);  // on the way to x = 0.5: a position the seek must get right

  // Play at 2x: time goes on; pause: it stays.
  wd.execute("const s = document.querySelector('#speed'); s.value = '2'; s.dispatchEvent(new Event('change', {bubbles: true}));"
             "document.querySelector('#play').click();");
  EXPECT_TRUE(wd.wait_until("document.querySelector('#play').dataset.playing === 'true'", 5s));
  EXPECT_TRUE(wd.wait_until("+document.querySelector('#sim-time').dataset.t > 1.8", 5s));
  wd.execute("document.querySelector('#play').click();");
  EXPECT_TRUE(wd.wait_until("document.querySelector('#play').dataset.playing === 'false'", 5s));
  const double paused_at = shown_time(wd);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(shown_time(wd), paused_at);
  keep_screenshot(wd, "view-recorded");
  EXPECT_EQ(nlohmann::json(wd.console_errors()), nlohmann::json::array());

  // A second view on the same port: an error that names the port, status 2.
  const Result busy = run_hil("view '" + run.string() + "' --port " + std::to_string(port_of(url)));
  EXPECT_EQ(busy.exit_code, 2);
  EXPECT_NE(busy.out.find("port " + std::to_string(port_of(url)) + " on 127.0.0.1 is in use"), std::string::npos) << busy.out;
  EXPECT_EQ(view.interrupt(10s), 0) << view.output();
}

}  // namespace
}  // namespace hil::test
