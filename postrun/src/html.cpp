#include "hil/postrun/html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hil::postrun {
namespace {

// SVG geometry: fixed size, plot area inside the margins.
constexpr double kW = 900, kH = 260;
constexpr double kLeft = 64, kRight = 16, kTop = 28, kBottom = 40;
constexpr double kPlotW = kW - kLeft - kRight, kPlotH = kH - kTop - kBottom;
constexpr std::size_t kMaxPoints = 1500;  // per series, for drawing
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

using Pt = std::pair<double, double>;       // (t, y)
using Runs = std::vector<std::vector<Pt>>;  // one polyline per run of finite samples

std::string esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string num(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

const char* mark_kind(const std::string& kind) {
  for (const char* k : {"fault", "detection", "recovery"})
    if (kind == k) return k;
  return "info";
}

const char* mark_colour(const std::string& kind) {
  const std::string k = mark_kind(kind);
  if (k == "fault") return "#d62728";
  if (k == "detection") return "#ff7f0e";
  if (k == "recovery") return "#2ca02c";
  return "#7f7f7f";
}

// Splits the series into runs of finite samples; above kMaxPoints, keeps only the min and the
// max (in time order) of each of kMaxPoints/2 buckets, so peaks stay visible.
Runs downsample(const Series& s) {
  const std::size_t n = std::min(s.t_s.size(), s.y.size());
  const std::size_t buckets = n <= kMaxPoints ? n : kMaxPoints / 2;
  Runs runs(1);
  auto push = [&](std::size_t i) { runs.back().emplace_back(s.t_s[i], s.y[i]); };
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;
    std::size_t imin = hi, imax = hi;  // hi means "none yet"
    auto flush = [&] {
      if (imin == hi) return;
      push(std::min(imin, imax));
      if (imin != imax) push(std::max(imin, imax));
      imin = imax = hi;
    };
    for (std::size_t i = lo; i < hi; ++i) {
      if (!std::isfinite(s.t_s[i]) || !std::isfinite(s.y[i])) {
        flush();
        if (!runs.back().empty()) runs.emplace_back();
        continue;
      }
      if (imin == hi || s.y[i] < s.y[imin]) imin = i;
      if (imax == hi || s.y[i] > s.y[imax]) imax = i;
    }
    flush();
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}

// A 1/2/5 x 10^k step giving about `target` ticks over the span.
double nice_step(double span, double target = 6) {
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

struct Axis {
  double lo, hi, step;
  int decimals;
};

Axis make_axis(double lo, double hi) {
  const double step = nice_step(hi - lo);
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 12);
  return {lo, hi, step, decimals};
}

std::vector<double> ticks(const Axis& a) {
  std::vector<double> out;
  for (double k = std::ceil(a.lo / a.step - 1e-9); k * a.step <= a.hi + a.step * 1e-9; k += 1)
    out.push_back(k == 0 ? 0.0 : k * a.step);  // no "-0"
  return out;
}

// The plotted ranges (data and marks, padded) and the mapping of data to SVG coordinates.
struct Frame {
  double xlo, xhi, ylo, yhi;
  double px(double t) const { return kLeft + (t - xlo) / (xhi - xlo) * kPlotW; }
  double py(double y) const { return kTop + (yhi - y) / (yhi - ylo) * kPlotH; }
};

Frame padded_frame(double xlo, double xhi, double ylo, double yhi, const std::vector<Mark>& marks) {
  for (const Mark& m : marks)
    if (std::isfinite(m.t_s)) xlo = std::min(xlo, m.t_s), xhi = std::max(xhi, m.t_s);
  if (xhi - xlo <= 0) xlo -= 1, xhi += 1;
  if (yhi - ylo <= 0) {
    const double pad = ylo != 0 ? 0.1 * std::abs(ylo) : 1.0;
    ylo -= pad, yhi += pad;
  } else {
    const double pad = 0.05 * (yhi - ylo);
    ylo -= pad, yhi += pad;
  }
  return {xlo, xhi, ylo, yhi};
}

// The <svg> element's opening, the frame, the legend along the top margin, the axis labels.
void svg_head(std::string& o, const Plot& p) {
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kW, 0) + "\" height=\"" + num(kH, 0) + "\" viewBox=\"0 0 " +
       num(kW, 0) + " " + num(kH, 0) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o += "<rect class=\"frame\" x=\"" + num(kLeft) + "\" y=\"" + num(kTop) + "\" width=\"" + num(kPlotW) + "\" height=\"" +
       num(kPlotH) + "\" fill=\"#fcfcfc\" stroke=\"#999\"/>\n";
  double lx = kLeft;
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const std::string c = kPalette[i % std::size(kPalette)];
    o += "<line x1=\"" + num(lx) + "\" y1=\"14\" x2=\"" + num(lx + 18) + "\" y2=\"14\" stroke=\"" + c +
         "\" stroke-width=\"2.5\"/><text class=\"legend\" x=\"" + num(lx + 22) + "\" y=\"18\">" + esc(p.series[i].name) +
         "</text>\n";
    lx += 40 + 6.5 * static_cast<double>(p.series[i].name.size());
  }
  o += "<text x=\"" + num(kLeft + kPlotW / 2) + "\" y=\"" + num(kH - 6) + "\" text-anchor=\"middle\">" + esc(p.x_label) +
       "</text>\n";
  o += "<text transform=\"translate(14," + num(kTop + kPlotH / 2) + ") rotate(-90)\" text-anchor=\"middle\">" + esc(p.y_label) +
       "</text>\n";
}

// Grid lines and tick labels.
void grid_svg(std::string& o, const Frame& f) {
  const Axis ax = make_axis(f.xlo, f.xhi), ay = make_axis(f.ylo, f.yhi);
  for (double t : ticks(ax))
    o += "<line x1=\"" + num(f.px(t)) + "\" y1=\"" + num(kTop) + "\" x2=\"" + num(f.px(t)) + "\" y2=\"" + num(kTop + kPlotH) +
         "\" stroke=\"#e4e4e4\"/><text class=\"xtick\" x=\"" + num(f.px(t)) + "\" y=\"" + num(kTop + kPlotH + 14) +
         "\" text-anchor=\"middle\">" + num(t, ax.decimals) + "</text>\n";
  for (double y : ticks(ay))
    o += "<line x1=\"" + num(kLeft) + "\" y1=\"" + num(f.py(y)) + "\" x2=\"" + num(kLeft + kPlotW) + "\" y2=\"" + num(f.py(y)) +
         "\" stroke=\"#e4e4e4\"/><text class=\"ytick\" x=\"" + num(kLeft - 5) + "\" y=\"" + num(f.py(y) + 4) +
         "\" text-anchor=\"end\">" + num(y, ay.decimals) + "</text>\n";
}

void data_svg(std::string& o, const std::vector<Runs>& data, const Frame& f) {
  for (std::size_t i = 0; i < data.size(); ++i) {
    const std::string c = kPalette[i % std::size(kPalette)];
    for (const auto& run : data[i]) {
      if (run.size() == 1) {
        o += "<circle cx=\"" + num(f.px(run[0].first)) + "\" cy=\"" + num(f.py(run[0].second)) + "\" r=\"1.5\" fill=\"" + c +
             "\"/>\n";
        continue;
      }
      o += "<polyline fill=\"none\" stroke=\"" + c + "\" stroke-width=\"1.2\" points=\"";
      for (const auto& [t, y] : run) o += num(f.px(t)) + "," + num(f.py(y)) + " ";
      o.back() = '"';
      o += "/>\n";
    }
  }
}

// Marks, labels staggered on three rows to limit overlap.
void marks_svg(std::string& o, const std::vector<Mark>& marks, const Frame& f) {
  for (std::size_t k = 0; k < marks.size(); ++k) {
    const Mark& m = marks[k];
    if (!std::isfinite(m.t_s)) continue;
    const double x = f.px(m.t_s);
    o += std::string("<line class=\"mark ") + mark_kind(m.kind) + "\" x1=\"" + num(x) + "\" y1=\"" + num(kTop) + "\" x2=\"" +
         num(x) + "\" y2=\"" + num(kTop + kPlotH) + "\" stroke=\"" + mark_colour(m.kind) +
         "\" stroke-width=\"1.2\" stroke-dasharray=\"5,3\"/><text x=\"" + num(x + 3) + "\" y=\"" +
         num(kTop + 11 + 11 * static_cast<double>(k % 3)) + "\" font-size=\"10\" fill=\"" + mark_colour(m.kind) + "\">" +
         esc(m.label) + "</text>\n";
  }
}

void plot_svg(std::string& o, const Plot& p, const std::vector<Mark>& marks) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<Runs> data;
  double xlo = inf, xhi = -inf, ylo = inf, yhi = -inf;
  for (const Series& s : p.series) {
    data.push_back(downsample(s));
    for (const auto& run : data.back())
      for (const auto& [t, y] : run) {
        xlo = std::min(xlo, t), xhi = std::max(xhi, t);
        ylo = std::min(ylo, y), yhi = std::max(yhi, y);
      }
  }
  svg_head(o, p);
  if (xlo > xhi) {
    o += "<text class=\"nodata\" x=\"" + num(kLeft + kPlotW / 2) + "\" y=\"" + num(kTop + kPlotH / 2) +
         "\" text-anchor=\"middle\" fill=\"#888\" font-size=\"16\">no data</text>\n</svg>\n";
    return;
  }
  const Frame f = padded_frame(xlo, xhi, ylo, yhi, marks);
  grid_svg(o, f);
  data_svg(o, data, f);
  marks_svg(o, marks, f);
  o += "</svg>\n";
}

constexpr const char* kCss = R"(body{font-family:system-ui,sans-serif;margin:24px auto;max-width:940px;color:#222;background:#fff}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ddd}h3{font-size:1em;margin:1em 0 .3em}
.badge{padding:2px 10px;border-radius:10px;color:#fff;font-size:.7em;vertical-align:middle}
.badge-recovered{background:#2ca02c}.badge-degraded{background:#e69500}.badge-lost{background:#d62728}.badge-unknown{background:#7f7f7f}
table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:3px 10px;text-align:left}th{background:#f4f4f4}
svg{border:1px solid #eee;background:#fff}pre{background:#f6f6f6;padding:10px;overflow:auto;font-size:.85em}
.dot{display:inline-block;width:9px;height:9px;border-radius:50%;margin-right:5px})";

}  // namespace

std::string render_plot_svg(const Plot& p, const std::vector<Mark>& marks) {
  std::string o;
  plot_svg(o, p, marks);
  return o;
}

std::string html_escape(const std::string& s) { return esc(s); }

std::string render_html(const HtmlReport& r) {
  const std::string verdict = r.verdict == "recovered" || r.verdict == "degraded" || r.verdict == "lost" ? r.verdict : "unknown";
  std::string o = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + esc(r.title) +
                  "</title>\n<style>\n" + kCss + "\n</style>\n</head>\n<body>\n";
  o += "<h1>" + esc(r.title) + " <span class=\"badge badge-" + verdict + "\">" + esc(r.verdict) + "</span></h1>\n";
  if (!r.summary.empty()) {
    o += "<table class=\"summary\">\n";
    for (const auto& [k, v] : r.summary) o += "<tr><th>" + esc(k) + "</th><td>" + esc(v) + "</td></tr>\n";
    o += "</table>\n";
  }
  if (!r.plots.empty()) o += "<h2>Plots</h2>\n";
  for (const Plot& p : r.plots) {
    o += "<div class=\"plot\">\n<h3>" + esc(p.title) + "</h3>\n";
    plot_svg(o, p, r.marks);
    o += "</div>\n";
  }
  o += "<h2>Timeline</h2>\n";
  if (r.marks.empty()) {
    o += "<p>No marks.</p>\n";
  } else {
    std::vector<Mark> sorted = r.marks;
    std::stable_sort(sorted.begin(), sorted.end(), [](const Mark& a, const Mark& b) { return a.t_s < b.t_s; });
    o += "<table class=\"timeline\">\n<tr><th>t [s]</th><th>kind</th><th>label</th></tr>\n";
    for (const Mark& m : sorted)
      o += "<tr><td>" + num(m.t_s, 3) + "</td><td><span class=\"dot\" style=\"background:" + mark_colour(m.kind) + "\"></span>" +
           esc(m.kind) + "</td><td>" + esc(m.label) + "</td></tr>\n";
    o += "</table>\n";
  }
  o += "<h2>Events</h2>\n<pre class=\"events\">";
  for (const std::string& e : r.events) o += esc(e) + "\n";
  if (r.events.empty()) o += "(none)\n";
  o += "</pre>\n</body>\n</html>\n";
  return o;
}

}  // namespace hil::postrun
