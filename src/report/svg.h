// The report's own small SVG writer: figures of one or more panels with linear
// or categorical axes, "nice" ticks, lines, bands, markers, bars and legends.
//
// A Panel stores primitives in DATA coordinates and maps them to pixels when
// the figure is rendered, so its ranges may be given before or after drawing
// (or left to fit the data). Every id in a figure's SVG is prefixed with the
// figure's id, so many figures can be inlined in one HTML document.
// Colours: the Okabe-Ito palette (colour-blind safe); series are also told
// apart by dashes and marker shapes so that a grey-scale print keeps them.
#pragma once

#include <deque>
#include <sstream>
#include <string>
#include <vector>

namespace wc::svg {

inline constexpr const char* kBlue = "#0072B2";
inline constexpr const char* kVermillion = "#D55E00";
inline constexpr const char* kOrange = "#E69F00";
inline constexpr const char* kSkyBlue = "#56B4E9";
inline constexpr const char* kGreen = "#009E73";
inline constexpr const char* kPurple = "#CC79A7";
inline constexpr const char* kBlack = "#000000";
inline constexpr const char* kGrey = "#777777";

// Escapes & < > " ' for XML text and attribute values, and drops the control
// characters XML 1.0 does not allow (all below 0x20 except tab, LF, CR).
std::string Escape(const std::string& text);

// Fixed-point with `decimals` digits; never "-0" (a negative zero or a value
// that rounds to zero prints without its sign). NaN prints "nan".
std::string Fmt(double value, int decimals);

// Axis ticks at multiples of 1, 2 or 5 x 10^k, at most about `target` + 1 of
// them, the first at or below `lo` and the last at or above `hi`; `lo`/`hi`
// of the result are those outermost ticks (the axis range). An empty or
// degenerate interval is widened; non-finite bounds give [0, 1].
struct Ticks {
  std::vector<double> at;
  std::vector<std::string> labels;
  double lo = 0, hi = 1, step = 1;
};
Ticks NiceTicks(double lo, double hi, int target = 5);

enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond, kCross };

struct Style {
  std::string stroke = "none";
  std::string fill = "none";  // a colour or "url(#id)" from Figure::Hatch()
  double stroke_width = 1.5;
  std::string dash;  // stroke-dasharray, e.g. "6 3"
  double fill_opacity = 1.0;
  Marker marker = Marker::kNone;
  double marker_size = 3.5;  // radius in pixels
};

// Convenience styles.
Style LineStyle(const char* colour, const std::string& dash = "", double width = 1.5);
Style MarkerStyle(const char* colour, Marker marker, bool filled = true);
Style FillStyle(const std::string& fill, double opacity = 1.0, const char* stroke = "none");

class Panel {
 public:
  // Numeric axes. Without a call, the axis fits the data (nice ticks).
  void SetX(double lo, double hi, const std::string& label);
  void SetY(double lo, double hi, const std::string& label);
  void LabelX(const std::string& label) { x_.label = label; }
  void LabelY(const std::string& label) { y_.label = label; }
  // Values the fitted range must include (e.g. 0 under bars).
  void IncludeX(double v) { x_.include.push_back(v); }
  void IncludeY(double v) { y_.include.push_back(v); }
  // Categorical axes: category i sits at coordinate i, the axis spans
  // [-0.5, n - 0.5]. `rotate` slants long x labels by 40 degrees.
  void SetXCategories(const std::vector<std::string>& names, const std::string& label,
                      bool rotate = false);
  // Category 0 at the top.
  void SetYCategories(const std::vector<std::string>& names, const std::string& label);
  void SetTitle(const std::string& title) { title_ = title; }

  // Primitives in data coordinates. A NaN breaks a polyline or a band.
  void Polyline(const std::vector<double>& xs, const std::vector<double>& ys, const Style& style);
  void Band(const std::vector<double>& xs, const std::vector<double>& lo,
            const std::vector<double>& hi, const Style& style);
  void Markers(const std::vector<double>& xs, const std::vector<double>& ys, const Style& style);
  void Rect(double x0, double y0, double x1, double y1, const Style& style);
  void Segment(double x0, double y0, double x1, double y1, const Style& style);
  // Vertical span over the full height (x0..x1), e.g. a marked stretch.
  void VSpan(double x0, double x1, const Style& style);
  // Horizontal / vertical line across the whole panel.
  void HLine(double y, const Style& style);
  void VLine(double x, const Style& style);
  // Text at a data point, offset by (dx, dy) pixels; anchor start|middle|end.
  void Text(double x, double y, const std::string& text, const std::string& anchor = "start",
            double dx = 0, double dy = 0);

 private:
  friend class Figure;
  struct Axis {
    bool set = false, categorical = false, rotate = false;
    double lo = 0, hi = 1;
    std::vector<double> include;
    std::vector<std::string> categories;
    std::string label;
  };
  enum class Kind { kPolyline, kBand, kMarkers, kRect, kSegment, kVSpan, kHLine, kVLine, kText };
  struct Prim {
    Kind kind;
    std::vector<double> xs, ys, ys2;
    Style style;
    std::string text, anchor;
    double dx = 0, dy = 0;
  };
  // The final axis range and ticks (fitted to the data where not set).
  Ticks Resolve(const Axis& axis, bool is_x) const;
  std::string Render(const std::string& clip_id) const;
  // Render's steps; Scale maps data to pixel coordinates (svg.cc).
  struct Scale;
  void DrawGrid(std::ostringstream& o, const Scale& sc) const;
  void DrawPrim(std::ostringstream& o, const Scale& sc, const Prim& p) const;
  void DrawPolyline(std::ostringstream& o, const Scale& sc, const Prim& p) const;
  void DrawBand(std::ostringstream& o, const Scale& sc, const Prim& p) const;
  void DrawTexts(std::ostringstream& o, const Scale& sc) const;
  void DrawTicks(std::ostringstream& o, const Scale& sc, size_t* x_label_chars,
                 size_t* y_label_chars) const;
  void DrawLabels(std::ostringstream& o, size_t x_label_chars, size_t y_label_chars) const;

  double left_ = 0, top_ = 0, width_ = 100, height_ = 100;
  Axis x_, y_;
  std::string title_;
  std::vector<Prim> prims_;
};

class Figure {
 public:
  // `id`: letters, digits, '-' and '_' (others are replaced by '_').
  Figure(const std::string& id, double width, double height, const std::string& title);
  // A plot area in figure pixels (margins for ticks and labels are outside
  // it: leave about 55 px left and 40 px below).
  Panel* AddPanel(double left, double top, double width, double height);
  // A legend entry, drawn in rows above the panels (the figure grows).
  void AddLegend(const std::string& label, const Style& style);
  // A diagonal-hatch fill of `colour`; returns "url(#<id>-hatch-<n>)".
  std::string Hatch(const char* colour);
  // The SVG element; `standalone` adds the XML prolog and draws the title.
  std::string Svg(bool standalone) const;
  const std::string& id() const { return id_; }

 private:
  std::string id_, title_;
  double width_, height_;
  std::deque<Panel> panels_;  // stable addresses for AddPanel()
  std::vector<std::pair<std::string, Style>> legend_;
  std::vector<std::string> hatches_;  // colours
};

}  // namespace wc::svg
