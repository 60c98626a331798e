#pragma once
// Small helpers for self-contained SVG reports: a document, shapes with a style, data plots
// with nice ticks, clipping, legends and a colour scale. Every report writer (trajectory report,
// profiles, bench) draws with these so that the reports look alike.
//
//   svg::Document doc(900, 500);
//   svg::Plot plot(doc, {60, 40, 380, 220}, {0, 10}, {-5, 5});    // frame in px, data ranges
//   plot.axes("t [s]", "N_i [N]", "Normal reactions");
//   plot.line(t, n1, svg::Style::line("#1b9e77", 1.5));
//   plot.horizontal(1.0, svg::Style::line("#d62728", 1).dashed(), "ε");
//   plot.legend({{"N_1", svg::Style::line("#1b9e77", 1.5)}});
//   std::string text = doc.str();
#include <string>
#include <vector>

namespace omniplan::svg {

// Text safe inside SVG elements and attribute values.
std::string escape(const std::string& text);
// A number for an SVG attribute: fixed, at most `decimals` decimals, trailing zeros dropped.
std::string num(double value, int decimals = 2);
// About how wide `text` is drawn at `size` px (an estimate that errs wide: DejaVu Sans, the
// documents' first font, is the widest of those named): 0.64 em a character, '@' 1 em, a space
// 0.32 em, bold 9 % wider; UTF-8 continuation bytes do not count.
double textWidth(const std::string& text, double size, bool bold = false);
// `text` when it is at most `width` px wide, else cut short and ended with "…" to fit.
std::string fitText(const std::string& text, double width, double size, bool bold = false);

struct Style {
  std::string stroke = "none";
  std::string fill = "none";
  double stroke_width = 1;
  double opacity = 1;  // of the whole element
  std::string dash;    // stroke-dasharray, e.g. "5 3"
  std::string extra;   // raw extra attributes, e.g. "stroke-linejoin=\"round\""

  static Style line(const std::string& colour, double width = 1.5);
  static Style filled(const std::string& colour, const std::string& outline = "none",
                      double width = 1);
  Style dashed(const std::string& pattern = "5 3") const;
  Style withOpacity(double o) const;
  std::string attributes() const;  // stroke=... fill=... as SVG attributes
};

struct TextStyle {
  double size = 12;
  std::string anchor = "start";  // start, middle, end
  std::string fill = "#222";
  bool bold = false;
  double rotate = 0;   // degrees, about the anchor point
  std::string family;  // empty: the document's default (sans-serif)
  bool halo = false;   // a white outline behind the glyphs, legible over data
};

struct Rect {
  double x = 0, y = 0, width = 0, height = 0;
  double right() const { return x + width; }
  double bottom() const { return y + height; }
};

struct Point {
  double x = 0, y = 0;
};

class Document {
 public:
  Document(double width, double height, const std::string& background = "white");
  double width() const { return width_; }
  double height() const { return height_; }

  void rect(const Rect& r, const Style& style, double corner_radius = 0);
  void circle(double cx, double cy, double r, const Style& style, const std::string& title = "");
  void line(double x1, double y1, double x2, double y2, const Style& style);
  void polyline(const std::vector<Point>& points, const Style& style);
  void polygon(const std::vector<Point>& points, const Style& style);
  void text(double x, double y, const std::string& text, const TextStyle& style = {});
  // A raw element (already escaped), e.g. a <path>.
  void raw(const std::string& element);

  // Everything drawn between beginClip and endClip is clipped to the rectangle.
  void beginClip(const Rect& r);
  void endClip();
  // A group with a tooltip (<title>), e.g. for one footprint disk.
  void beginGroup(const std::string& title = "");
  void endGroup();

  std::string str() const;  // the complete SVG document

 private:
  double width_, height_;
  std::string background_;
  std::string defs_, body_;
  int next_id_ = 0;
};

// About `target` round tick values covering [lo, hi] (steps 1, 2, 2.5 or 5 × 10^k).
std::vector<double> niceTicks(double lo, double hi, int target = 6);
// A tick label with just enough decimals for the step.
std::string tickLabel(double value, double step);
// [lo, hi] widened by `fraction` of its span on each side (a zero span becomes ±1 or ±|lo|/10).
struct Range {
  double lo = 0, hi = 1;
  Range padded(double fraction) const;
  Range including(double value) const;
  double span() const { return hi - lo; }
};
// The range of a set of values (ignoring non-finite ones).
Range rangeOf(const std::vector<double>& values);
Range rangeOf(const std::vector<std::vector<double>>& series);

// A rectangular panel that maps data (x, y) to pixels, y up.
class Plot {
 public:
  // With equal_aspect the frame is shrunk (and centred) so that one data unit has the same
  // length on both axes, as a map needs.
  Plot(Document& doc, Rect frame, Range x, Range y, bool equal_aspect = false);
  const Rect& frame() const { return frame_; }
  const Range& xRange() const { return x_; }
  const Range& yRange() const { return y_; }
  double px(double x) const;
  double py(double y) const;
  double scaleX() const;  // pixels per data unit
  double scaleY() const;
  Document& doc() { return *doc_; }

  // Frame, grid, ticks with labels, axis labels and the title above the frame (26 px above, so
  // that a legend "above" fits between them). Without x_ticks the x axis has no numeric ticks
  // (a categorical axis, labelled by the caller).
  void axes(const std::string& x_label, const std::string& y_label, const std::string& title = "",
            bool grid = true, bool x_ticks = true);
  // Data-space drawing, clipped to the frame. line() thins very long series to about two
  // points per pixel column (keeping each column's min and max, so no spike disappears).
  void line(const std::vector<double>& xs, const std::vector<double>& ys, const Style& style);
  // A step function: value ys[k] on [xs[k], xs[k+1]).
  void steps(const std::vector<double>& xs, const std::vector<double>& ys, const Style& style);
  void horizontal(double y, const Style& style, const std::string& label = "");
  void vertical(double x, const Style& style, const std::string& label = "");
  void band(double x0, double x1, const Style& style);  // vertical band over the full height
  void circle(double x, double y, double r_data, const Style& style, const std::string& title = "");
  void polygon(const std::vector<Point>& data_points, const Style& style);
  void rect(double x0, double y0, double x1, double y1, const Style& style);
  void marker(double x, double y, double r_px, const Style& style, const std::string& title = "");

  struct LegendEntry {
    std::string label;
    Style style;  // drawn as a short line (no fill) or a swatch (fill)
  };
  // Legend box inside the frame at a corner: "top-right", "top-left", "bottom-right",
  // "bottom-left"; or "above": one row between the title and the frame.
  void legend(const std::vector<LegendEntry>& entries, const std::string& corner = "top-right");

 private:
  Document* doc_;
  Rect frame_;
  Range x_, y_;
};

// Colour scale from low (red) through pale to high (blue), t ∈ [0, 1] (clamped): a diverging,
// colour-blind-safe scale (ColorBrewer RdYlBu).
std::string scaleColour(double t);
// Horizontal colour bar with ticks for values lo..hi in `r`, and a label above it.
void colourBar(Document& doc, const Rect& r, Range values, const std::string& label);

}  // namespace omniplan::svg
