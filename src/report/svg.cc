// The report's SVG writer (see svg.h): tick selection, data-to-pixel mapping
// and the markup of panels, legends and figures.
#include "report/svg.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace wc::svg {

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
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
        out += "&#39;";
        break;
      default:
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') break;  // not XML
        out += ch;
    }
  }
  return out;
}

std::string Fmt(double value, int decimals) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), value);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

Ticks NiceTicks(double lo, double hi, int target) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (hi < lo) std::swap(lo, hi);
  const double scale = std::max({std::abs(lo), std::abs(hi), 1e-12});
  if (hi - lo <= 1e-9 * scale) {  // degenerate: widen around the value
    const double pad = lo == 0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= pad;
    hi += pad;
  }
  target = std::max(1, target);
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  }
  const double first = std::floor(lo / step + 1e-9);
  const double last = std::ceil(hi / step - 1e-9);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  for (double k = first; k <= last + 0.5; k += 1) {
    const double v = k * step;
    t.at.push_back(v);
    t.labels.push_back(Fmt(v, decimals));
  }
  t.lo = first * step;
  t.hi = last * step;
  t.step = step;
  return t;
}

Style LineStyle(const char* colour, const std::string& dash, double width) {
  Style s;
  s.stroke = colour;
  s.dash = dash;
  s.stroke_width = width;
  return s;
}

Style MarkerStyle(const char* colour, Marker marker, bool filled) {
  Style s;
  s.stroke = colour;
  s.fill = filled ? colour : "#ffffff";
  s.stroke_width = 1.2;
  s.marker = marker;
  return s;
}

Style FillStyle(const std::string& fill, double opacity, const char* stroke) {
  Style s;
  s.fill = fill;
  s.fill_opacity = opacity;
  s.stroke = stroke;
  s.stroke_width = 1;
  return s;
}

namespace {

constexpr double kCharWidth = 6.4;  // approximate advance of an 11 px glyph
const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";

std::string P(double px) { return Fmt(px, 1); }

std::string StyleAttrs(const Style& s, bool with_fill = true) {
  std::string a;
  a += " fill=\"" + Escape(with_fill ? s.fill : "none") + "\"";
  if (with_fill && s.fill != "none" && s.fill_opacity < 1)
    a += " fill-opacity=\"" + Fmt(s.fill_opacity, 2) + "\"";
  a += " stroke=\"" + Escape(s.stroke) + "\"";
  if (s.stroke != "none") {
    a += " stroke-width=\"" + Fmt(s.stroke_width, 2) + "\"";
    if (!s.dash.empty()) a += " stroke-dasharray=\"" + Escape(s.dash) + "\"";
  }
  return a;
}

void MarkerShape(std::ostringstream& o, Marker m, double cx, double cy, double r) {
  switch (m) {
    case Marker::kNone:
      return;
    case Marker::kCircle:
      o << "<circle cx=\"" << P(cx) << "\" cy=\"" << P(cy) << "\" r=\"" << P(r) << "\"/>";
      return;
    case Marker::kSquare:
      o << "<rect x=\"" << P(cx - r) << "\" y=\"" << P(cy - r) << "\" width=\"" << P(2 * r)
        << "\" height=\"" << P(2 * r) << "\"/>";
      return;
    case Marker::kTriangle:
      o << "<path d=\"M" << P(cx) << "," << P(cy - 1.2 * r) << "L" << P(cx + 1.1 * r) << ","
        << P(cy + 0.8 * r) << "L" << P(cx - 1.1 * r) << "," << P(cy + 0.8 * r) << "Z\"/>";
      return;
    case Marker::kDiamond:
      o << "<path d=\"M" << P(cx) << "," << P(cy - 1.3 * r) << "L" << P(cx + 1.3 * r) << ","
        << P(cy) << "L" << P(cx) << "," << P(cy + 1.3 * r) << "L" << P(cx - 1.3 * r) << "," << P(cy)
        << "Z\"/>";
      return;
    case Marker::kCross:
      o << "<path d=\"M" << P(cx - r) << "," << P(cy - r) << "L" << P(cx + r) << "," << P(cy + r)
        << "M" << P(cx - r) << "," << P(cy + r) << "L" << P(cx + r) << "," << P(cy - r)
        << "\" fill=\"none\"/>";
      return;
  }
}

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

void Panel::SetX(double lo, double hi, const std::string& label) {
  x_.set = true;
  x_.categorical = false;
  x_.lo = lo;
  x_.hi = hi;
  x_.label = label;
}

void Panel::SetY(double lo, double hi, const std::string& label) {
  y_.set = true;
  y_.categorical = false;
  y_.lo = lo;
  y_.hi = hi;
  y_.label = label;
}

void Panel::SetXCategories(const std::vector<std::string>& names, const std::string& label,
                           bool rotate) {
  x_.set = x_.categorical = true;
  x_.categories = names;
  x_.rotate = rotate;
  x_.label = label;
}

void Panel::SetYCategories(const std::vector<std::string>& names, const std::string& label) {
  y_.set = y_.categorical = true;
  y_.categories = names;
  y_.label = label;
}

void Panel::Polyline(const std::vector<double>& xs, const std::vector<double>& ys,
                     const Style& style) {
  prims_.push_back({Kind::kPolyline, xs, ys, {}, style, "", "", 0, 0});
}

void Panel::Band(const std::vector<double>& xs, const std::vector<double>& lo,
                 const std::vector<double>& hi, const Style& style) {
  prims_.push_back({Kind::kBand, xs, lo, hi, style, "", "", 0, 0});
}

void Panel::Markers(const std::vector<double>& xs, const std::vector<double>& ys,
                    const Style& style) {
  prims_.push_back({Kind::kMarkers, xs, ys, {}, style, "", "", 0, 0});
}

void Panel::Rect(double x0, double y0, double x1, double y1, const Style& style) {
  prims_.push_back({Kind::kRect, {x0, x1}, {y0, y1}, {}, style, "", "", 0, 0});
}

void Panel::Segment(double x0, double y0, double x1, double y1, const Style& style) {
  prims_.push_back({Kind::kSegment, {x0, x1}, {y0, y1}, {}, style, "", "", 0, 0});
}

void Panel::VSpan(double x0, double x1, const Style& style) {
  prims_.push_back({Kind::kVSpan, {x0, x1}, {}, {}, style, "", "", 0, 0});
}

void Panel::HLine(double y, const Style& style) {
  prims_.push_back({Kind::kHLine, {}, {y}, {}, style, "", "", 0, 0});
}

void Panel::VLine(double x, const Style& style) {
  prims_.push_back({Kind::kVLine, {x}, {}, {}, style, "", "", 0, 0});
}

void Panel::Text(double x, double y, const std::string& text, const std::string& anchor, double dx,
                 double dy) {
  prims_.push_back({Kind::kText, {x}, {y}, {}, Style(), text, anchor, dx, dy});
}

Ticks Panel::Resolve(const Axis& axis, bool is_x) const {
  if (axis.categorical) {
    Ticks t;
    const int n = static_cast<int>(axis.categories.size());
    for (int i = 0; i < n; ++i) {
      t.at.push_back(i);
      t.labels.push_back(axis.categories[i]);
    }
    // y categories run downwards: category 0 at the top.
    t.lo = is_x ? -0.5 : n - 0.5;
    t.hi = is_x ? n - 0.5 : -0.5;
    return t;
  }
  if (axis.set) {
    Ticks t = NiceTicks(axis.lo, axis.hi);
    Ticks inside;
    const double tol = 1e-9 * std::max(1.0, std::abs(axis.hi - axis.lo));
    for (size_t i = 0; i < t.at.size(); ++i) {
      if (t.at[i] >= std::min(axis.lo, axis.hi) - tol &&
          t.at[i] <= std::max(axis.lo, axis.hi) + tol) {
        inside.at.push_back(t.at[i]);
        inside.labels.push_back(t.labels[i]);
      }
    }
    inside.lo = axis.lo;
    inside.hi = axis.hi;
    inside.step = t.step;
    if (inside.hi == inside.lo) inside.hi = inside.lo + 1;
    return inside;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto take = [&](double v) {
    if (Finite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (double v : axis.include) take(v);
  for (const Prim& p : prims_) {
    if (is_x) {
      if (p.kind == Kind::kHLine) continue;
      for (double v : p.xs) take(v);
    } else {
      if (p.kind == Kind::kVSpan || p.kind == Kind::kVLine) continue;
      for (double v : p.ys) take(v);
      for (double v : p.ys2) take(v);
    }
  }
  if (lo > hi) lo = 0, hi = 1;
  return NiceTicks(lo, hi);
}

struct Panel::Scale {
  Ticks xt, yt;
  double left, top, width, height, right, bottom;
  double X(double x) const { return left + (x - xt.lo) / (xt.hi - xt.lo) * width; }
  double Y(double y) const { return top + height - (y - yt.lo) / (yt.hi - yt.lo) * height; }
};

// Grid lines at the ticks (numeric axes only).
void Panel::DrawGrid(std::ostringstream& o, const Scale& sc) const {
  o << "<g stroke=\"#e3e3e3\" stroke-width=\"1\">";
  if (!x_.categorical)
    for (double v : sc.xt.at)
      o << "<line x1=\"" << P(sc.X(v)) << "\" y1=\"" << P(top_) << "\" x2=\"" << P(sc.X(v))
        << "\" y2=\"" << P(sc.bottom) << "\"/>";
  if (!y_.categorical)
    for (double v : sc.yt.at)
      o << "<line x1=\"" << P(left_) << "\" y1=\"" << P(sc.Y(v)) << "\" x2=\"" << P(sc.right)
        << "\" y2=\"" << P(sc.Y(v)) << "\"/>";
  o << "</g>";
}

// Runs of finite points as polylines (a lone point as a dot), then markers.
void Panel::DrawPolyline(std::ostringstream& o, const Scale& sc, const Prim& p) const {
  const Style& s = p.style;
  o << "<g" << StyleAttrs(s, false) << " stroke-linejoin=\"round\">";
  std::string pts;
  int n = 0;
  double last_x = 0, last_y = 0;
  auto flush = [&]() {
    if (n == 1)
      o << "<circle cx=\"" << P(last_x) << "\" cy=\"" << P(last_y) << "\" r=\""
        << P(std::max(1.0, s.stroke_width)) << "\" fill=\"" << Escape(s.stroke) << "\"/>";
    else if (n > 1)
      o << "<polyline points=\"" << pts << "\"/>";
    pts.clear();
    n = 0;
  };
  for (size_t i = 0; i < p.xs.size() && i < p.ys.size(); ++i) {
    if (!Finite(p.xs[i]) || !Finite(p.ys[i])) {
      flush();
      continue;
    }
    last_x = sc.X(p.xs[i]);
    last_y = sc.Y(p.ys[i]);
    if (n) pts += ' ';
    pts += P(last_x) + "," + P(last_y);
    ++n;
  }
  flush();
  o << "</g>";
  if (s.marker == Marker::kNone) return;
  o << "<g" << StyleAttrs(s) << ">";
  for (size_t i = 0; i < p.xs.size() && i < p.ys.size(); ++i)
    if (Finite(p.xs[i]) && Finite(p.ys[i]))
      MarkerShape(o, s.marker, sc.X(p.xs[i]), sc.Y(p.ys[i]), s.marker_size);
  o << "</g>";
}

// One polygon per run of finite points between the two curves.
void Panel::DrawBand(std::ostringstream& o, const Scale& sc, const Prim& p) const {
  o << "<g" << StyleAttrs(p.style) << ">";
  size_t i = 0;
  const size_t n = std::min({p.xs.size(), p.ys.size(), p.ys2.size()});
  auto ok = [&](size_t k) { return Finite(p.xs[k]) && Finite(p.ys[k]) && Finite(p.ys2[k]); };
  while (i < n) {
    if (!ok(i)) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < n && ok(j)) ++j;
    std::string pts;
    for (size_t k = i; k < j; ++k) pts += P(sc.X(p.xs[k])) + "," + P(sc.Y(p.ys2[k])) + " ";
    for (size_t k = j; k-- > i;) pts += P(sc.X(p.xs[k])) + "," + P(sc.Y(p.ys[k])) + " ";
    pts.pop_back();
    o << "<polygon points=\"" << pts << "\"/>";
    i = j;
  }
  o << "</g>";
}

// One clipped primitive (text is drawn unclipped, by DrawTexts).
void Panel::DrawPrim(std::ostringstream& o, const Scale& sc, const Prim& p) const {
  const Style& s = p.style;
  switch (p.kind) {
    case Kind::kPolyline:
      DrawPolyline(o, sc, p);
      break;
    case Kind::kBand:
      DrawBand(o, sc, p);
      break;
    case Kind::kMarkers: {
      o << "<g" << StyleAttrs(s) << ">";
      for (size_t i = 0; i < p.xs.size() && i < p.ys.size(); ++i)
        if (Finite(p.xs[i]) && Finite(p.ys[i]))
          MarkerShape(o, s.marker == Marker::kNone ? Marker::kCircle : s.marker, sc.X(p.xs[i]),
                      sc.Y(p.ys[i]), s.marker_size);
      o << "</g>";
      break;
    }
    case Kind::kRect: {
      if (!Finite(p.xs[0]) || !Finite(p.xs[1]) || !Finite(p.ys[0]) || !Finite(p.ys[1])) break;
      const double x0 = sc.X(p.xs[0]), x1 = sc.X(p.xs[1]), y0 = sc.Y(p.ys[0]), y1 = sc.Y(p.ys[1]);
      o << "<rect x=\"" << P(std::min(x0, x1)) << "\" y=\"" << P(std::min(y0, y1)) << "\" width=\""
        << P(std::abs(x1 - x0)) << "\" height=\"" << P(std::abs(y1 - y0)) << "\"" << StyleAttrs(s)
        << "/>";
      break;
    }
    case Kind::kSegment:
      if (!Finite(p.xs[0]) || !Finite(p.xs[1]) || !Finite(p.ys[0]) || !Finite(p.ys[1])) break;
      o << "<line x1=\"" << P(sc.X(p.xs[0])) << "\" y1=\"" << P(sc.Y(p.ys[0])) << "\" x2=\""
        << P(sc.X(p.xs[1])) << "\" y2=\"" << P(sc.Y(p.ys[1])) << "\"" << StyleAttrs(s, false)
        << "/>";
      break;
    case Kind::kVSpan: {
      if (!Finite(p.xs[0]) || !Finite(p.xs[1])) break;
      const double x0 = sc.X(p.xs[0]), x1 = sc.X(p.xs[1]);
      o << "<rect x=\"" << P(std::min(x0, x1)) << "\" y=\"" << P(top_) << "\" width=\""
        << P(std::abs(x1 - x0)) << "\" height=\"" << P(height_) << "\"" << StyleAttrs(s) << "/>";
      break;
    }
    case Kind::kHLine:
      if (!Finite(p.ys[0])) break;
      o << "<line x1=\"" << P(left_) << "\" y1=\"" << P(sc.Y(p.ys[0])) << "\" x2=\"" << P(sc.right)
        << "\" y2=\"" << P(sc.Y(p.ys[0])) << "\"" << StyleAttrs(s, false) << "/>";
      break;
    case Kind::kVLine:
      if (!Finite(p.xs[0])) break;
      o << "<line x1=\"" << P(sc.X(p.xs[0])) << "\" y1=\"" << P(top_) << "\" x2=\""
        << P(sc.X(p.xs[0])) << "\" y2=\"" << P(sc.bottom) << "\"" << StyleAttrs(s, false) << "/>";
      break;
    case Kind::kText:
      break;
  }
}

void Panel::DrawTexts(std::ostringstream& o, const Scale& sc) const {
  for (const Prim& p : prims_) {
    if (p.kind != Kind::kText || !Finite(p.xs[0]) || !Finite(p.ys[0])) continue;
    o << "<text x=\"" << P(sc.X(p.xs[0]) + p.dx) << "\" y=\"" << P(sc.Y(p.ys[0]) + p.dy)
      << "\" text-anchor=\"" << Escape(p.anchor) << "\" font-size=\"10.5\">" << Escape(p.text)
      << "</text>";
  }
}

// Ticks and tick labels; the longest label of each axis, in characters.
void Panel::DrawTicks(std::ostringstream& o, const Scale& sc, size_t* x_label_chars,
                      size_t* y_label_chars) const {
  o << "<g font-size=\"11\" fill=\"#222\">";
  for (size_t i = 0; i < sc.xt.at.size(); ++i) {
    const double px = sc.X(sc.xt.at[i]);
    o << "<line x1=\"" << P(px) << "\" y1=\"" << P(sc.bottom) << "\" x2=\"" << P(px) << "\" y2=\""
      << P(sc.bottom + 4) << "\" stroke=\"#444\"/>";
    if (x_.rotate)
      o << "<text transform=\"translate(" << P(px + 3) << "," << P(sc.bottom + 10)
        << ") rotate(-40)\" text-anchor=\"end\">" << Escape(sc.xt.labels[i]) << "</text>";
    else
      o << "<text x=\"" << P(px) << "\" y=\"" << P(sc.bottom + 15) << "\" text-anchor=\"middle\">"
        << Escape(sc.xt.labels[i]) << "</text>";
    *x_label_chars = std::max(*x_label_chars, sc.xt.labels[i].size());
  }
  for (size_t i = 0; i < sc.yt.at.size(); ++i) {
    const double py = sc.Y(sc.yt.at[i]);
    o << "<line x1=\"" << P(left_ - 4) << "\" y1=\"" << P(py) << "\" x2=\"" << P(left_)
      << "\" y2=\"" << P(py) << "\" stroke=\"#444\"/>";
    o << "<text x=\"" << P(left_ - 6) << "\" y=\"" << P(py + 3.8) << "\" text-anchor=\"end\">"
      << Escape(sc.yt.labels[i]) << "</text>";
    *y_label_chars = std::max(*y_label_chars, sc.yt.labels[i].size());
  }
  o << "</g>";
}

// Axis labels, clear of the tick labels, and the title.
void Panel::DrawLabels(std::ostringstream& o, size_t x_label_chars, size_t y_label_chars) const {
  const double bottom = top_ + height_;
  o << "<g font-size=\"12\" fill=\"#000\">";
  if (!x_.label.empty()) {
    const double below = x_.rotate ? 16 + 0.65 * kCharWidth * x_label_chars : 30;
    o << "<text x=\"" << P(left_ + width_ / 2) << "\" y=\"" << P(bottom + below + 2)
      << "\" text-anchor=\"middle\">" << Escape(x_.label) << "</text>";
  }
  if (!y_.label.empty()) {
    const double px = left_ - 12 - kCharWidth * y_label_chars;
    o << "<text transform=\"translate(" << P(px) << "," << P(top_ + height_ / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">" << Escape(y_.label) << "</text>";
  }
  if (!title_.empty())
    o << "<text x=\"" << P(left_) << "\" y=\"" << P(top_ - 6) << "\" font-weight=\"bold\">"
      << Escape(title_) << "</text>";
  o << "</g>";
}

std::string Panel::Render(const std::string& clip_id) const {
  const Scale sc{Resolve(x_, true), Resolve(y_, false), left_,         top_, width_,
                 height_,           left_ + width_,     top_ + height_};
  std::ostringstream o;
  o << "<g class=\"panel\">";
  o << "<clipPath id=\"" << clip_id << "\"><rect x=\"" << P(left_ - 5) << "\" y=\"" << P(top_ - 5)
    << "\" width=\"" << P(width_ + 10) << "\" height=\"" << P(height_ + 10) << "\"/></clipPath>";
  DrawGrid(o, sc);
  o << "<g clip-path=\"url(#" << clip_id << ")\">";
  for (const Prim& p : prims_) DrawPrim(o, sc, p);
  o << "</g>";
  DrawTexts(o, sc);
  o << "<rect x=\"" << P(left_) << "\" y=\"" << P(top_) << "\" width=\"" << P(width_)
    << "\" height=\"" << P(height_) << "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1\"/>";
  size_t x_label_chars = 0, y_label_chars = 0;
  DrawTicks(o, sc, &x_label_chars, &y_label_chars);
  DrawLabels(o, x_label_chars, y_label_chars);
  o << "</g>";
  return o.str();
}

Figure::Figure(const std::string& id, double width, double height, const std::string& title)
    : id_(id), title_(title), width_(width), height_(height) {
  for (char& c : id_)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  if (id_.empty() || std::isdigit(static_cast<unsigned char>(id_[0]))) id_ = "f" + id_;
}

Panel* Figure::AddPanel(double left, double top, double width, double height) {
  panels_.emplace_back();
  Panel* p = &panels_.back();
  p->left_ = left;
  p->top_ = top;
  p->width_ = width;
  p->height_ = height;
  return p;
}

void Figure::AddLegend(const std::string& label, const Style& style) {
  legend_.push_back({label, style});
}

std::string Figure::Hatch(const char* colour) {
  hatches_.push_back(colour);
  return "url(#" + id_ + "-hatch-" + std::to_string(hatches_.size() - 1) + ")";
}

std::string Figure::Svg(bool standalone) const {
  // Legend layout: entries left to right, wrapping at the figure's width.
  struct Placed {
    double x, y;
  };
  std::vector<Placed> at;
  const double row_h = 18, x0 = 12;
  double x = x0, y = 0;
  int rows = legend_.empty() ? 0 : 1;
  for (const auto& [label, style] : legend_) {
    const double w = 30 + kCharWidth * label.size() + 18;
    if (x > x0 && x + w > width_ - 8) {
      x = x0;
      y += row_h;
      ++rows;
    }
    at.push_back({x, y});
    x += w;
  }
  const double title_h = standalone ? 24 : 0;
  const double legend_h = rows ? rows * row_h + 6 : 0;
  const double total_h = height_ + title_h + legend_h;
  std::ostringstream o;
  if (standalone) o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << id_ << "\" width=\"" << P(width_)
    << "\" height=\"" << P(total_h) << "\" viewBox=\"0 0 " << P(width_) << " " << P(total_h)
    << "\" role=\"img\" aria-labelledby=\"" << id_ << "-title\" font-family=\"" << kFont << "\">";
  o << "<title id=\"" << id_ << "-title\">" << Escape(title_) << "</title>";
  if (!hatches_.empty()) {
    o << "<defs>";
    for (size_t i = 0; i < hatches_.size(); ++i)
      o << "<pattern id=\"" << id_ << "-hatch-" << i
        << "\" patternUnits=\"userSpaceOnUse\" width=\"6\" height=\"6\" "
           "patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\""
        << Escape(hatches_[i])
        << "\"/><line x1=\"1.5\" y1=\"0\" x2=\"1.5\" y2=\"6\" "
           "stroke=\"#ffffff\" stroke-width=\"1.6\"/></pattern>";
    o << "</defs>";
  }
  o << "<rect width=\"" << P(width_) << "\" height=\"" << P(total_h) << "\" fill=\"#ffffff\"/>";
  if (standalone)
    o << "<text x=\"" << P(x0) << "\" y=\"17\" font-size=\"13\" font-weight=\"bold\">"
      << Escape(title_) << "</text>";
  if (!legend_.empty()) {
    o << "<g class=\"legend\" font-size=\"11\" transform=\"translate(0," << P(title_h + 4)
      << ")\">";
    for (size_t i = 0; i < legend_.size(); ++i) {
      const Style& s = legend_[i].second;
      const double lx = at[i].x, cy = at[i].y + 9;
      const bool swatch = s.fill != "none" && s.marker == Marker::kNone;
      if (swatch)
        o << "<rect x=\"" << P(lx) << "\" y=\"" << P(cy - 5) << "\" width=\"24\" height=\"10\""
          << StyleAttrs(s) << "/>";
      else if (s.stroke != "none" &&
               (s.marker == Marker::kNone || !s.dash.empty() || s.fill == "none"))
        o << "<line x1=\"" << P(lx) << "\" y1=\"" << P(cy) << "\" x2=\"" << P(lx + 24) << "\" y2=\""
          << P(cy) << "\"" << StyleAttrs(s, false) << "/>";
      if (s.marker != Marker::kNone) {
        o << "<g" << StyleAttrs(s) << ">";
        std::ostringstream m;
        MarkerShape(m, s.marker, lx + 12, cy, s.marker_size);
        o << m.str() << "</g>";
      }
      o << "<text x=\"" << P(lx + 30) << "\" y=\"" << P(cy + 3.8) << "\">"
        << Escape(legend_[i].first) << "</text>";
    }
    o << "</g>";
  }
  o << "<g transform=\"translate(0," << P(title_h + legend_h) << ")\">";
  int n = 0;
  for (const Panel& p : panels_) o << p.Render(id_ + "-clip-" + std::to_string(n++));
  o << "</g></svg>";
  if (standalone) o << "\n";
  return o.str();
}

}  // namespace wc::svg
