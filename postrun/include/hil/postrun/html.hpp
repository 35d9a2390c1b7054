#pragma once
// Renders a self-contained HTML page for a fault-drill run. The plots are inline
// SVG (no JavaScript, no network, no external files), so the page opens in any browser offline.
// Pure: no I/O; the caller writes the returned string wherever it wants.

#include <string>
#include <utility>
#include <vector>

namespace hil::postrun {

struct Series {
  std::string name;
  std::vector<double> t_s;  // t_s.size() == y.size() (extra samples of the longer one are ignored)
  std::vector<double> y;    // non-finite values break the drawn line
};

struct Plot {
  std::string title;
  std::string y_label;
  std::vector<Series> series;
  std::string x_label = "t [s]";  // the series' t_s is this quantity (a campaign's atlas: the swept parameter)
};

struct Mark {
  double t_s;
  std::string label;
  std::string kind;  // "fault", "detection", "recovery", "info" (anything else is drawn as "info")
};

struct HtmlReport {
  std::string title;                                         // e.g. "Drill tilt-hex-rotor1: recovered"
  std::string verdict;                                       // "recovered" | "degraded" | "lost" (coloured badge)
  std::vector<std::pair<std::string, std::string>> summary;  // key/value table rows shown at the top
  std::vector<Plot> plots;                                   // each drawn as one SVG chart, x axis = time [s]
  std::vector<Mark> marks;                                   // vertical lines drawn on every plot + a timeline table
  std::vector<std::string> events;                           // event lines shown in a <pre> block at the end
};

// A complete "<!DOCTYPE html>" document. All text is HTML-escaped. Long series are downsampled
// for drawing (at most ~1500 points per series, keeping each bucket's min and max).
std::string render_html(const HtmlReport& r);

// One plot as an inline <svg> element (as render_html draws each), for pages of their own
// (`hil reproduce`); and HTML text escaping.
std::string render_plot_svg(const Plot& p, const std::vector<Mark>& marks);
std::string html_escape(const std::string& s);

}  // namespace hil::postrun
