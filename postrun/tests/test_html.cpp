#include "hil/postrun/html.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace hil::postrun;

namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

struct Px {
  double x, y;
};

// The points of every <polyline> in the document, in order.
std::vector<std::vector<Px>> polylines(const std::string& html) {
  std::vector<std::vector<Px>> out;
  static const std::regex re("<polyline[^>]*points=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it) {
    std::istringstream in((*it)[1].str());
    std::vector<Px> pts;
    double x, y;
    char comma;
    while (in >> x >> comma >> y) pts.push_back({x, y});
    out.push_back(pts);
  }
  return out;
}

struct Frame {
  double x, y, w, h;
};

Frame first_frame(const std::string& html) {
  static const std::regex re(
      "<rect class=\"frame\" x=\"([-0-9.]+)\" y=\"([-0-9.]+)\" width=\"([-0-9.]+)\" height=\"([-0-9.]+)\"");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(html, m, re));
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
}

std::vector<std::string> texts_of_class(const std::string& html, const std::string& cls) {
  std::vector<std::string> out;
  const std::regex re("<text class=\"" + cls + "\"[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1].str());
  return out;
}

Series ramp(const std::string& name, std::size_t n, double dt, double slope) {
  Series s{name, {}, {}};
  for (std::size_t i = 0; i < n; ++i) {
    s.t_s.push_back(static_cast<double>(i) * dt);
    s.y.push_back(slope * static_cast<double>(i) * dt);
  }
  return s;
}

}  // namespace

TEST(ReportHtml, CompleteDocumentWithOneSvgPerPlot) {
  HtmlReport r;
  r.title = "Drill tilt-hex-rotor1: recovered";
  r.verdict = "recovered";
  r.summary = {{"airframe", "tilt-hex"}, {"max tilt", "12.3 deg"}};
  r.plots = {{"Attitude", "angle [deg]", {ramp("roll", 100, 0.01, 1), ramp("pitch", 100, 0.01, -1)}},
             {"Thrust", "thrust [N]", {ramp("rotor1", 100, 0.01, 2)}},
             {"Empty", "x", {}}};
  r.events = {"t=1.0 fault injected", "t=1.2 detected"};
  const std::string html = render_html(r);

  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_EQ(count(html, "<svg"), 3u);
  EXPECT_EQ(count(html, "</svg>"), 3u);
  EXPECT_EQ(count(html, "<table"), count(html, "</table>"));
  EXPECT_EQ(count(html, "<pre"), 1u);
  EXPECT_EQ(count(html, "t [s]</text>"), 3u);  // x label on every plot
  for (const char* s : {"angle [deg]", "thrust [N]", ">roll<", ">pitch<", ">rotor1<", "tilt-hex", "12.3 deg", "badge-recovered",
                        "t=1.0 fault injected\nt=1.2 detected\n"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // Series get distinct colours.
  const std::regex stroke("<polyline fill=\"none\" stroke=\"(#[0-9a-f]{6})\"");
  std::vector<std::string> colours;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), stroke); it != std::sregex_iterator(); ++it)
    colours.push_back((*it)[1].str());
  ASSERT_EQ(colours.size(), 3u);
  EXPECT_NE(colours[0], colours[1]);
  // Self-contained: no scripts, no external resources.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
}

TEST(ReportHtml, EscapesAllText) {
  const std::string evil = "<script>&\"'";
  const std::string escaped = "&lt;script&gt;&amp;&quot;&#39;";
  HtmlReport r;
  r.title = evil;
  r.verdict = evil;
  r.summary = {{evil, evil}};
  r.plots = {{evil, evil, {Series{evil, {0, 1}, {0, 1}}}}};
  r.marks = {{0.5, evil, evil}};
  r.events = {evil};
  const std::string html = render_html(r);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("&\""), std::string::npos);
  EXPECT_GE(count(html, escaped), 10u);
  EXPECT_NE(html.find("<title>" + escaped + "</title>"), std::string::npos);
  EXPECT_NE(html.find("badge-unknown"), std::string::npos);  // unknown verdict -> neutral badge
}

TEST(ReportHtml, DownsamplingKeepsSpikeAndDip) {
  constexpr std::size_t n = 50'000, spike = 31'337, dip = 7'001;
  Series s{"rate", {}, {}};
  for (std::size_t i = 0; i < n; ++i) {
    s.t_s.push_back(static_cast<double>(i) * 0.002);
    s.y.push_back(0.1 * std::sin(static_cast<double>(i) * 0.01));
  }
  s.y[spike] = 100.0;
  s.y[dip] = -50.0;
  HtmlReport r;
  r.plots = {{"Rates", "rate [deg/s]", {s}}};
  const std::string html = render_html(r);

  const auto lines = polylines(html);
  ASSERT_EQ(lines.size(), 1u);
  const auto& pts = lines[0];
  EXPECT_LE(pts.size(), 1600u);
  EXPECT_GE(pts.size(), 500u);
  const Frame f = first_frame(html);
  // y range = [-50, 100] padded by 5 %: the spike sits 0.05/1.1 of the height below the top.
  const auto top = std::min_element(pts.begin(), pts.end(), [](Px a, Px b) { return a.y < b.y; });
  const auto bottom = std::max_element(pts.begin(), pts.end(), [](Px a, Px b) { return a.y < b.y; });
  EXPECT_NEAR(top->y, f.y + f.h * 0.05 / 1.1, 0.1);
  EXPECT_NEAR(bottom->y, f.y + f.h * (1 - 0.05 / 1.1), 0.1);
  // ...and at the right time.
  const double t_end = static_cast<double>(n - 1) * 0.002;
  EXPECT_NEAR(top->x, f.x + f.w * (static_cast<double>(spike) * 0.002) / t_end, 0.1);
  EXPECT_NEAR(bottom->x, f.x + f.w * (static_cast<double>(dip) * 0.002) / t_end, 0.1);
  // Points stay in time order.
  EXPECT_TRUE(std::is_sorted(pts.begin(), pts.end(), [](Px a, Px b) { return a.x < b.x; }));
}

TEST(ReportHtml, NonFiniteValuesSplitThePolyline) {
  Series s = ramp("alt", 10, 0.1, 1);
  s.y[4] = std::numeric_limits<double>::quiet_NaN();
  HtmlReport r;
  r.plots = {{"Altitude", "z [m]", {s}}};
  auto lines = polylines(render_html(r));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), 4u);
  EXPECT_EQ(lines[1].size(), 5u);

  // Infinity too, also in a long (downsampled) series; no "nan"/"inf" ever reaches the SVG.
  Series big = ramp("alt", 20'000, 0.002, 1);
  big.y[5'000] = std::numeric_limits<double>::infinity();
  big.t_s[12'000] = std::numeric_limits<double>::quiet_NaN();
  r.plots = {{"Altitude", "z [m]", {big}}};
  const std::string html = render_html(r);
  lines = polylines(html);
  EXPECT_EQ(lines.size(), 3u);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  EXPECT_EQ(html.find("inf"), std::string::npos);
}

TEST(ReportHtml, EmptyPlotsRenderNoData) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  HtmlReport r;
  r.marks = {{1.0, "fault", "fault"}};
  r.plots = {{"No series", "y", {}},
             {"Empty series", "y", {Series{"a", {}, {}}}},
             {"All NaN", "y", {Series{"b", {0, 1}, {nan, nan}}}},
             {"Mismatched", "y", {Series{"c", {0, 1, 2}, {}}}}};
  const std::string html = render_html(r);
  EXPECT_EQ(count(html, "<svg"), 4u);
  EXPECT_EQ(count(html, ">no data</text>"), 4u);
  EXPECT_EQ(count(html, "<polyline"), 0u);

  const std::string bare = render_html(HtmlReport{});
  EXPECT_EQ(bare.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(count(bare, "<svg"), 0u);
}

TEST(ReportHtml, MarksDrawnOnEveryPlotAndListedInTimeline) {
  HtmlReport r;
  r.plots = {{"A", "a", {ramp("a", 1001, 0.01, 1)}}, {"B", "b", {ramp("b", 1001, 0.01, 2)}}};
  r.marks = {
      {6.0, "recovered", "recovery"}, {2.5, "rotor 1 off", "fault"}, {3.0, "detected", "detection"}, {4.0, "note", "info"}};
  const std::string html = render_html(r);
  for (const char* kind : {"fault", "detection", "recovery", "info"})
    EXPECT_EQ(count(html, std::string("<line class=\"mark ") + kind + "\""), 2u) << kind;
  EXPECT_EQ(count(html, "stroke-dasharray"), 8u);
  EXPECT_NE(html.find("stroke=\"#d62728\" stroke-width=\"1.2\" stroke-dasharray"), std::string::npos);  // fault red
  // The fault line sits at t = 2.5 of the [0, 10] s axis.
  const Frame f = first_frame(html);
  const std::regex fault("<line class=\"mark fault\" x1=\"([0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, fault));
  EXPECT_NEAR(std::stod(m[1]), f.x + f.w * 0.25, 0.1);
  // Timeline table, sorted by time.
  const auto table = html.substr(html.find("<table class=\"timeline\">"));
  const auto p_fault = table.find("rotor 1 off"), p_det = table.find("detected"), p_rec = table.find("recovered");
  ASSERT_NE(p_fault, std::string::npos);
  EXPECT_LT(p_fault, p_det);
  EXPECT_LT(p_det, p_rec);
  EXPECT_NE(table.find("<td>2.500</td>"), std::string::npos);
  EXPECT_NE(table.find("<td>6.000</td>"), std::string::npos);
}

TEST(ReportHtml, NiceRoundTicks) {
  HtmlReport r;
  r.plots = {{"P", "y", {ramp("y", 201, 0.1, 0.5)}}};  // t in [0, 20], y in [0, 10]
  const std::string html = render_html(r);
  EXPECT_EQ(texts_of_class(html, "xtick"), (std::vector<std::string>{"0", "5", "10", "15", "20"}));
  EXPECT_EQ(texts_of_class(html, "ytick"), (std::vector<std::string>{"0", "2", "4", "6", "8", "10"}));

  r.plots = {{"P", "y", {ramp("y", 101, 0.01, 0.5)}}};  // t in [0, 1], y in [0, 0.5]
  const std::string small = render_html(r);
  EXPECT_EQ(texts_of_class(small, "xtick"), (std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
  EXPECT_EQ(texts_of_class(small, "ytick").front(), "0.0");
}

TEST(ReportHtml, FlatSeriesIsCentred) {
  HtmlReport r;
  r.plots = {{"Flat", "y", {Series{"c", {0, 1, 2}, {3, 3, 3}}}}, {"Zero", "y", {Series{"z", {0, 1}, {0, 0}}}}};
  const std::string html = render_html(r);
  const Frame f = first_frame(html);
  const auto lines = polylines(html);
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& line : lines)
    for (const Px& p : line) EXPECT_NEAR(p.y, f.y + f.h / 2, 0.1);
  EXPECT_EQ(texts_of_class(html, "ytick").front(), "2.7");  // 3 +- 10 %
}
