// reproduce.json, reproduce.html and the terminal table of `hil reproduce`.
#include <string>

#include "hil/reproduce/rows.hpp"

namespace hil::reproduce {

std::vector<RowDef> all_rows(bool search) {
  std::vector<RowDef> rows = fast_rows();
  for (RowDef& d : flight_rows(search)) rows.push_back(std::move(d));
  return rows;
}

nlohmann::json to_json(const Row& r) {
  return {{"id", r.id},
          {"seed", r.seed},
          {"title", r.title},
          {"source", r.source},
          {"paper_value", r.paper_value},
          {"our_value", r.our_value},
          {"command", r.command},
          {"tolerance", r.tolerance},
          {"verdict", r.verdict()},
          {"reason", r.reason},
          {"run_dirs", r.run_dirs},
          {"data", r.data}};
}

nlohmann::json rows_json(const std::vector<Row>& rows) {
  nlohmann::json j = {{"rows", nlohmann::json::array()}, {"agree", 0}, {"differ", 0}};
  for (const Row& r : rows) {
    j["rows"].push_back(to_json(r));
    j[r.agrees ? "agree" : "differ"] = j[r.agrees ? "agree" : "differ"].get<int>() + 1;
  }
  return j;
}

namespace {

constexpr const char* kCss = R"(body{font-family:system-ui,sans-serif;margin:24px auto;max-width:1100px;color:#222;background:#fff}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ddd}h3{font-size:1em;margin:1em 0 .3em}
table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:top;font-size:.9em}
th{background:#f4f4f4}svg{border:1px solid #eee;background:#fff}.agrees{color:#2ca02c;font-weight:bold}
.differs{color:#d62728;font-weight:bold}code{font-size:.85em})";

}  // namespace

std::string render_reproduce_html(const std::vector<Row>& rows) {
  using postrun::html_escape;
  std::string o = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>hil reproduce</title>\n<style>\n" +
                  std::string(kCss) + "\n</style>\n</head>\n<body>\n<h1>The seed papers' results beside ours</h1>\n";
  o += "<p>Seed 000: Michieletto, Ryll, Franchi, IEEE T-RO 2018. Seed 001: Orelli, MSc thesis, Sapienza 2025. Seed 003: "
       "Morbidi, Bicego, Ryll, Franchi, IROS 2018. docs/reproduce.md explains every row.</p>\n";
  o += "<table>\n<tr><th>id</th><th>where</th><th>paper</th><th>ours</th><th>how</th><th>tolerance</th><th>verdict</th><th>reason</th></tr>\n";
  for (const Row& r : rows)
    o += "<tr><td><a href=\"#" + html_escape(r.id) + "\">" + html_escape(r.id) + "</a></td><td>" + html_escape(r.source) + "</td><td>" +
         html_escape(r.paper_value) + "</td><td>" + html_escape(r.our_value) + "</td><td><code>" + html_escape(r.command) +
         "</code></td><td>" + html_escape(r.tolerance) + "</td><td class=\"" + r.verdict() + "\">" + r.verdict() + "</td><td>" +
         html_escape(r.reason) + "</td></tr>\n";
  o += "</table>\n";
  for (const Row& r : rows) {
    if (r.plots.empty()) continue;
    o += "<h2 id=\"" + html_escape(r.id) + "\">" + html_escape(r.id + ": " + r.title) + " <span class=\"" + r.verdict() + "\">" +
         r.verdict() + "</span></h2>\n";
    for (const postrun::Plot& p : r.plots) {
      o += "<h3>" + html_escape(p.title) + "</h3>\n" + postrun::render_plot_svg(p, r.marks);
    }
    for (const std::string& d : r.run_dirs) o += "<p>run: <code>" + html_escape(d) + "</code></p>\n";
  }
  o += "</body>\n</html>\n";
  return o;
}

std::string rows_table(const std::vector<Row>& rows) {
  std::string o;
  for (const Row& r : rows) {
    o += "  " + r.id + std::string(r.id.size() < 22 ? 22 - r.id.size() : 1, ' ') + r.verdict() + "  " + r.source + "\n";
    o += "      paper: " + r.paper_value + "\n      ours:  " + r.our_value + "\n";
    if (!r.agrees) o += "      why:   " + r.reason + "\n";
  }
  return o;
}

}  // namespace hil::reproduce
