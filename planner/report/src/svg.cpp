#include "omniplan/report/svg.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace omniplan::svg {

namespace {

std::string attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + value + "\"";
}
std::string attr(const char* name, double value) {
  return attr(name, num(value));
}

std::string pointList(const std::vector<Point>& points) {
  std::string s;
  s.reserve(points.size() * 14);
  for (const Point& p : points) {
    if (!s.empty()) s += ' ';
    s += num(p.x) + "," + num(p.y);
  }
  return s;
}

}  // namespace

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(double value, int decimals) {
  if (!std::isfinite(value)) return "0";
  std::string s = fmt::format("{:.{}f}", value, decimals);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

double textWidth(const std::string& text, double size, bool bold) {
  double em = 0;
  for (const unsigned char c : text)
    if ((c & 0xC0) != 0x80) em += c == '@' ? 1.0 : c == ' ' ? 0.32 : 0.64;
  return em * size * (bold ? 1.09 : 1.0);
}

std::string fitText(const std::string& text, double width, double size, bool bold) {
  if (textWidth(text, size, bold) <= width) return text;
  const std::string ellipsis = "\u2026";
  std::string cut = text;
  while (!cut.empty() && textWidth(cut + ellipsis, size, bold) > width) {
    // The last character: its continuation bytes, then its first byte.
    while (!cut.empty() && (static_cast<unsigned char>(cut.back()) & 0xC0) == 0x80) cut.pop_back();
    if (!cut.empty()) cut.pop_back();
  }
  return cut + ellipsis;
}

// ---- Style ----

Style Style::line(const std::string& colour, double width) {
  Style s;
  s.stroke = colour;
  s.stroke_width = width;
  return s;
}

Style Style::filled(const std::string& colour, const std::string& outline, double width) {
  Style s;
  s.fill = colour;
  s.stroke = outline;
  s.stroke_width = width;
  return s;
}

Style Style::dashed(const std::string& pattern) const {
  Style s = *this;
  s.dash = pattern;
  return s;
}

Style Style::withOpacity(double o) const {
  Style s = *this;
  s.opacity = o;
  return s;
}

std::string Style::attributes() const {
  std::string a = attr("fill", fill) + attr("stroke", stroke);
  if (stroke != "none") a += attr("stroke-width", stroke_width);
  if (opacity < 1) a += attr("opacity", num(opacity, 3));
  if (!dash.empty()) a += attr("stroke-dasharray", dash);
  if (!extra.empty()) a += " " + extra;
  return a;
}

// ---- Document ----

Document::Document(double width, double height, const std::string& background)
    : width_(width), height_(height), background_(background) {}

void Document::rect(const Rect& r, const Style& style, double corner_radius) {
  body_ += "<rect" + attr("x", r.x) + attr("y", r.y) + attr("width", r.width) +
           attr("height", r.height) + (corner_radius > 0 ? attr("rx", corner_radius) : "") +
           style.attributes() + "/>\n";
}

void Document::circle(double cx, double cy, double r, const Style& style,
                      const std::string& title) {
  body_ += "<circle" + attr("cx", cx) + attr("cy", cy) + attr("r", r) + style.attributes();
  body_ += title.empty() ? "/>\n" : "><title>" + escape(title) + "</title></circle>\n";
}

void Document::line(double x1, double y1, double x2, double y2, const Style& style) {
  body_ += "<line" + attr("x1", x1) + attr("y1", y1) + attr("x2", x2) + attr("y2", y2) +
           style.attributes() + "/>\n";
}

void Document::polyline(const std::vector<Point>& points, const Style& style) {
  if (points.empty()) return;
  body_ += "<polyline" + attr("points", pointList(points)) + style.attributes() +
           " stroke-linejoin=\"round\"/>\n";
}

void Document::polygon(const std::vector<Point>& points, const Style& style) {
  if (points.empty()) return;
  body_ += "<polygon" + attr("points", pointList(points)) + style.attributes() + "/>\n";
}

void Document::text(double x, double y, const std::string& text, const TextStyle& style) {
  body_ += "<text" + attr("x", x) + attr("y", y) + attr("font-size", style.size) +
           attr("fill", style.fill);
  if (style.anchor != "start") body_ += attr("text-anchor", style.anchor);
  if (style.bold) body_ += attr("font-weight", "bold");
  if (!style.family.empty()) body_ += attr("font-family", style.family);
  if (style.halo)
    body_ +=
        " stroke=\"white\" stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\"";
  if (style.rotate != 0)
    body_ += attr("transform", "rotate(" + num(style.rotate) + " " + num(x) + " " + num(y) + ")");
  body_ += ">" + escape(text) + "</text>\n";
}

void Document::raw(const std::string& element) {
  body_ += element + "\n";
}

void Document::beginClip(const Rect& r) {
  const std::string id = "clip" + std::to_string(next_id_++);
  defs_ += "<clipPath id=\"" + id + "\"><rect" + attr("x", r.x) + attr("y", r.y) +
           attr("width", r.width) + attr("height", r.height) + "/></clipPath>\n";
  body_ += "<g clip-path=\"url(#" + id + ")\">\n";
}

void Document::endClip() {
  body_ += "</g>\n";
}

void Document::beginGroup(const std::string& title) {
  body_ += "<g>";
  if (!title.empty()) body_ += "<title>" + escape(title) + "</title>";
  body_ += "\n";
}

void Document::endGroup() {
  body_ += "</g>\n";
}

std::string Document::str() const {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\"" + attr("width", width_) +
         attr("height", height_) + attr("viewBox", "0 0 " + num(width_) + " " + num(height_)) +
         " font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  if (!defs_.empty()) out += "<defs>\n" + defs_ + "</defs>\n";
  if (!background_.empty() && background_ != "none")
    out += "<rect width=\"100%\" height=\"100%\"" + attr("fill", background_) + "/>\n";
  return out + body_ + "</svg>\n";
}

// ---- Ticks and ranges ----

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || hi <= lo || target < 1) return ticks;
  // The step 1, 2, 2.5 or 5 × 10^k nearest above (hi − lo)/target; smaller when that would
  // leave fewer than two ticks in the range.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double raw = (hi - lo) / (target + 2 * attempt);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    double step = 10 * magnitude;
    for (double m : {1.0, 2.0, 2.5, 5.0})
      if (m * magnitude >= raw) {
        step = m * magnitude;
        break;
      }
    ticks.clear();
    const double first = std::ceil(lo / step - 1e-9) * step;
    for (double t = first; t <= hi + 1e-9 * step; t += step)
      ticks.push_back(std::abs(t) < 1e-9 * step ? 0.0 : t);
    if (ticks.size() >= 3) break;
  }
  return ticks;
}

std::string tickLabel(double value, double step) {
  int decimals = 0;
  while (decimals < 6 && std::abs(step * std::pow(10.0, decimals) -
                                  std::round(step * std::pow(10.0, decimals))) > 1e-6)
    ++decimals;
  return num(value, decimals);
}

Range Range::padded(double fraction) const {
  if (!(hi > lo)) {
    const double d = lo == 0 ? 1.0 : std::abs(lo) / 10;
    return {lo - d, hi + d};
  }
  const double d = (hi - lo) * fraction;
  return {lo - d, hi + d};
}

Range Range::including(double value) const {
  return {std::min(lo, value), std::max(hi, value)};
}

Range rangeOf(const std::vector<double>& values) {
  Range r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (double v : values)
    if (std::isfinite(v)) r = {std::min(r.lo, v), std::max(r.hi, v)};
  if (!(r.lo <= r.hi)) return {0, 1};
  return r;
}

Range rangeOf(const std::vector<std::vector<double>>& series) {
  std::vector<double> all;
  for (const auto& s : series) all.insert(all.end(), s.begin(), s.end());
  return rangeOf(all);
}

// ---- Plot ----

Plot::Plot(Document& doc, Rect frame, Range x, Range y, bool equal_aspect)
    : doc_(&doc), frame_(frame), x_(x), y_(y) {
  if (!(x_.hi > x_.lo)) x_ = x_.padded(0);
  if (!(y_.hi > y_.lo)) y_ = y_.padded(0);
  if (equal_aspect) {
    const double scale = std::min(frame.width / x_.span(), frame.height / y_.span());
    const double w = scale * x_.span(), h = scale * y_.span();
    frame_ = {frame.x + (frame.width - w) / 2, frame.y + (frame.height - h) / 2, w, h};
  }
}

double Plot::scaleX() const {
  return frame_.width / x_.span();
}
double Plot::scaleY() const {
  return frame_.height / y_.span();
}
double Plot::px(double x) const {
  return frame_.x + (x - x_.lo) * scaleX();
}
double Plot::py(double y) const {
  return frame_.bottom() - (y - y_.lo) * scaleY();
}

void Plot::axes(const std::string& x_label, const std::string& y_label, const std::string& title,
                bool grid, bool x_ticks) {
  const Style grid_style = Style::line("#e3e3e3", 1);
  const Style tick_style = Style::line("#555", 1);
  TextStyle label;
  label.size = 11;
  label.fill = "#444";

  const std::vector<double> xt = niceTicks(x_.lo, x_.hi, std::max(2, int(frame_.width / 70)));
  const std::vector<double> yt = niceTicks(y_.lo, y_.hi, std::max(2, int(frame_.height / 45)));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : x_ticks ? xt : std::vector<double>{}) {
    const double x = px(t);
    if (grid) doc_->line(x, frame_.y, x, frame_.bottom(), grid_style);
    doc_->line(x, frame_.bottom(), x, frame_.bottom() + 4, tick_style);
    TextStyle s = label;
    s.anchor = "middle";
    doc_->text(x, frame_.bottom() + 16, tickLabel(t, xstep), s);
  }
  for (double t : yt) {
    const double y = py(t);
    if (grid) doc_->line(frame_.x, y, frame_.right(), y, grid_style);
    doc_->line(frame_.x - 4, y, frame_.x, y, tick_style);
    TextStyle s = label;
    s.anchor = "end";
    doc_->text(frame_.x - 7, y + 4, tickLabel(t, ystep), s);
  }
  doc_->rect(frame_, Style::line("#555", 1));
  TextStyle axis_label;
  axis_label.size = 12;
  axis_label.anchor = "middle";
  axis_label.fill = "#222";
  if (!x_label.empty())
    doc_->text(frame_.x + frame_.width / 2, frame_.bottom() + 33, x_label, axis_label);
  if (!y_label.empty()) {
    // Room for the widest tick label left of the frame.
    std::size_t widest = 0;
    for (double t : yt) widest = std::max(widest, tickLabel(t, ystep).size());
    TextStyle s = axis_label;
    s.rotate = -90;
    const double x = frame_.x - 14 - 6.5 * double(widest);
    doc_->text(x, frame_.y + frame_.height / 2, y_label, s);
  }
  if (!title.empty()) {
    TextStyle s;
    s.size = 13;
    s.bold = true;
    doc_->text(frame_.x, frame_.y - 26, title, s);
  }
}

void Plot::line(const std::vector<double>& xs, const std::vector<double>& ys, const Style& style) {
  const std::size_t n = std::min(xs.size(), ys.size());
  if (n == 0) return;
  std::vector<Point> points;
  const std::size_t columns = static_cast<std::size_t>(std::max(1.0, frame_.width));
  if (n <= 4 * columns) {
    points.reserve(n);
    for (std::size_t k = 0; k < n; ++k) points.push_back({px(xs[k]), py(ys[k])});
  } else {
    // Per pixel column: first, min, max and last point in their time order.
    std::size_t k = 0;
    while (k < n) {
      const double column = std::floor(px(xs[k]));
      std::size_t end = k;
      std::size_t lo = k, hi = k;
      while (end < n && std::floor(px(xs[end])) == column) {
        if (ys[end] < ys[lo]) lo = end;
        if (ys[end] > ys[hi]) hi = end;
        ++end;
      }
      std::size_t keep[4] = {k, std::min(lo, hi), std::max(lo, hi), end - 1};
      for (int j = 0; j < 4; ++j)
        if (j == 0 || keep[j] != keep[j - 1]) points.push_back({px(xs[keep[j]]), py(ys[keep[j]])});
      k = end;
    }
  }
  doc_->beginClip(frame_);
  doc_->polyline(points, style);
  doc_->endClip();
}

void Plot::steps(const std::vector<double>& xs, const std::vector<double>& ys, const Style& style) {
  const std::size_t n = std::min(xs.size(), ys.size());
  std::vector<double> sx, sy;
  sx.reserve(2 * n);
  sy.reserve(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      sx.push_back(xs[k]);
      sy.push_back(ys[k - 1]);
    }
    sx.push_back(xs[k]);
    sy.push_back(ys[k]);
  }
  line(sx, sy, style);
}

void Plot::horizontal(double y, const Style& style, const std::string& label) {
  if (y < y_.lo || y > y_.hi) return;
  doc_->line(frame_.x, py(y), frame_.right(), py(y), style);
  if (!label.empty()) {
    TextStyle s;
    s.size = 11;
    s.anchor = "end";
    s.fill = style.stroke;
    s.halo = true;
    doc_->text(frame_.right() - 4, py(y) - 4, label, s);
  }
}

void Plot::vertical(double x, const Style& style, const std::string& label) {
  if (x < x_.lo || x > x_.hi) return;
  doc_->line(px(x), frame_.y, px(x), frame_.bottom(), style);
  if (!label.empty()) {
    TextStyle s;
    s.size = 11;
    s.fill = style.stroke;
    s.halo = true;
    doc_->text(px(x) + 3, frame_.y + 12, label, s);
  }
}

void Plot::band(double x0, double x1, const Style& style) {
  const double a = std::clamp(px(std::min(x0, x1)), frame_.x, frame_.right());
  const double b = std::clamp(px(std::max(x0, x1)), frame_.x, frame_.right());
  doc_->rect({a, frame_.y, std::max(b - a, 1.0), frame_.height}, style);
}

void Plot::circle(double x, double y, double r_data, const Style& style, const std::string& title) {
  doc_->circle(px(x), py(y), r_data * scaleX(), style, title);
}

void Plot::polygon(const std::vector<Point>& data_points, const Style& style) {
  std::vector<Point> points;
  points.reserve(data_points.size());
  for (const Point& p : data_points) points.push_back({px(p.x), py(p.y)});
  doc_->polygon(points, style);
}

void Plot::rect(double x0, double y0, double x1, double y1, const Style& style) {
  doc_->rect({px(std::min(x0, x1)), py(std::max(y0, y1)), std::abs(x1 - x0) * scaleX(),
              std::abs(y1 - y0) * scaleY()},
             style);
}

void Plot::marker(double x, double y, double r_px, const Style& style, const std::string& title) {
  doc_->circle(px(x), py(y), r_px, style, title);
}

void Plot::legend(const std::vector<LegendEntry>& entries, const std::string& corner) {
  if (entries.empty()) return;
  TextStyle s;
  s.size = 11;
  auto swatch = [&](double x, double cy, const Style& st) {
    if (st.fill != "none")
      doc_->rect({x, cy - 5, 18, 10}, st);
    else
      doc_->line(x, cy, x + 18, cy, st);
  };
  auto labelWidth = [](const std::string& label) {
    // About 6.6 px per character at 11 px (UTF-8 continuation bytes do not count).
    double w = 0;
    for (unsigned char c : label)
      if ((c & 0xC0) != 0x80) w += 6.6;
    return w;
  };
  if (corner == "above") {
    // One row above the frame, under the title.
    double x = frame_.x;
    const double cy = frame_.y - 10;
    for (const LegendEntry& e : entries) {
      swatch(x, cy, e.style);
      doc_->text(x + 24, cy + 4, e.label, s);
      x += 24 + labelWidth(e.label) + 12;
    }
    return;
  }
  double longest = 0;
  for (const LegendEntry& e : entries) longest = std::max(longest, labelWidth(e.label));
  const double row = 16, w = 36 + longest, h = 8 + row * double(entries.size());
  const bool right = corner.find("right") != std::string::npos;
  const bool bottom = corner.find("bottom") != std::string::npos;
  const double x = right ? frame_.right() - w - 6 : frame_.x + 6;
  const double y = bottom ? frame_.bottom() - h - 6 : frame_.y + 6;
  doc_->rect({x, y, w, h}, Style::filled("white", "#bbb", 1).withOpacity(0.9), 3);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const double cy = y + 4 + row * (double(k) + 0.5);
    swatch(x + 6, cy, entries[k].style);
    doc_->text(x + 30, cy + 4, entries[k].label, s);
  }
}

// ---- Colour ----

std::string scaleColour(double t) {
  // ColorBrewer RdYlBu (7 classes), interpolated.
  static const double stops[7][3] = {{215, 48, 39},   {252, 141, 89},  {254, 224, 144},
                                     {255, 255, 191}, {224, 243, 248}, {145, 191, 219},
                                     {69, 117, 180}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * 6;
  const int k = std::min(5, static_cast<int>(t));
  const double f = t - k;
  int c[3];
  for (int i = 0; i < 3; ++i)
    c[i] = static_cast<int>(std::lround(stops[k][i] + f * (stops[k + 1][i] - stops[k][i])));
  return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
}

void colourBar(Document& doc, const Rect& r, Range values, const std::string& label) {
  const int pieces = 60;
  for (int k = 0; k < pieces; ++k) {
    const double t = (k + 0.5) / pieces;
    doc.rect({r.x + r.width * k / pieces, r.y, r.width / pieces + 0.6, r.height},
             Style::filled(scaleColour(t)));
  }
  doc.rect(r, Style::line("#555", 1));
  if (!(values.hi > values.lo)) values = values.padded(0);
  const std::vector<double> ticks = niceTicks(values.lo, values.hi, 5);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
  TextStyle s;
  s.size = 10;
  s.anchor = "middle";
  s.fill = "#444";
  for (double t : ticks) {
    const double x = r.x + r.width * (t - values.lo) / values.span();
    doc.line(x, r.bottom(), x, r.bottom() + 3, Style::line("#555", 1));
    doc.text(x, r.bottom() + 13, tickLabel(t, step), s);
  }
  TextStyle l;
  l.size = 11;
  doc.text(r.x, r.y - 5, label, l);
}

}  // namespace omniplan::svg
