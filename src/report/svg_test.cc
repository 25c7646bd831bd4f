// Tests of the report's SVG writer: escaping, number formatting, tick
// selection, the data-to-pixel mapping, NaN breaks, ids and legends.
#include "report/svg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

namespace wc::svg {
namespace {

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Svg, EscapeMarkupQuotesAndControlCharacters) {
  EXPECT_EQ(Escape("a<b & \"c\" 'd' >"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39; &gt;");
  EXPECT_EQ(Escape(std::string("x\x01y\tz\x1f")), "xy\tz");
  EXPECT_EQ(Escape("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 passes through
}

TEST(Svg, FmtNeverPrintsNegativeZero) {
  EXPECT_EQ(Fmt(-0.0, 1), "0.0");
  EXPECT_EQ(Fmt(-0.004, 2), "0.00");
  EXPECT_EQ(Fmt(-0.006, 2), "-0.01");
  EXPECT_EQ(Fmt(12.345, 1), "12.3");
  EXPECT_EQ(Fmt(NAN, 2), "nan");
}

TEST(Svg, NiceTicksKnownCases) {
  Ticks t = NiceTicks(0, 10);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"0", "2", "4", "6", "8", "10"}));
  t = NiceTicks(0.13, 0.87);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
  EXPECT_DOUBLE_EQ(t.lo, 0.0);
  EXPECT_DOUBLE_EQ(t.hi, 1.0);
  t = NiceTicks(-3.7, 12.1);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"-5", "0", "5", "10", "15"}));
  t = NiceTicks(-0.3, 0.3);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"-0.4", "-0.2", "0.0", "0.2", "0.4"}));
  t = NiceTicks(1200, 4800);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"1000", "2000", "3000", "4000", "5000"}));
}

TEST(Svg, NiceTicksDegenerateAndNonFinite) {
  Ticks t = NiceTicks(5, 5);
  EXPECT_LT(t.lo, 5);
  EXPECT_GT(t.hi, 5);
  t = NiceTicks(0, 0);
  EXPECT_LT(t.lo, 0);
  EXPECT_GT(t.hi, 0);
  t = NiceTicks(NAN, 3);
  EXPECT_DOUBLE_EQ(t.lo, 0);
  EXPECT_DOUBLE_EQ(t.hi, 1);
  t = NiceTicks(9, 1);  // reversed
  EXPECT_LE(t.lo, 1);
  EXPECT_GE(t.hi, 9);
}

TEST(Svg, NiceTicksPropertiesOnRandomRanges) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), e(-4, 5);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, e(rng));
    double lo = u(rng) * scale, hi = u(rng) * scale;
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-9 * scale) continue;
    const Ticks t = NiceTicks(lo, hi, 5);
    ASSERT_GE(t.at.size(), 2u);
    EXPECT_LE(t.at.size(), 7u) << lo << " " << hi;
    EXPECT_LE(t.at.front(), lo + 1e-9 * scale);
    EXPECT_GE(t.at.back(), hi - 1e-9 * scale);
    // The step is 1, 2 or 5 times a power of ten, and ticks are evenly spaced.
    const double m = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-9));
    EXPECT_TRUE(std::abs(m - 1) < 1e-6 || std::abs(m - 2) < 1e-6 || std::abs(m - 5) < 1e-6) << m;
    for (size_t i = 1; i < t.at.size(); ++i)
      EXPECT_NEAR(t.at[i] - t.at[i - 1], t.step, 1e-9 * t.step);
    // Labels are distinct (enough decimals) and none is "-0".
    std::set<std::string> distinct(t.labels.begin(), t.labels.end());
    EXPECT_EQ(distinct.size(), t.labels.size()) << lo << " " << hi;
    for (const std::string& l : t.labels)
      EXPECT_FALSE(l[0] == '-' && l.find_first_not_of("-0.") == std::string::npos) << l;
  }
}

TEST(Svg, DataToPixelMappingAndNaNBreaks) {
  Figure f("map", 200, 150, "t");
  Panel* p = f.AddPanel(50, 10, 100, 100);
  p->SetX(0, 10, "x (s)");
  p->SetY(0, 10, "y (deg)");
  p->Polyline({0, 5, NAN, 8, 10}, {0, 5, 1, 8, 10}, LineStyle(kBlue));
  p->Markers({10}, {0}, MarkerStyle(kVermillion, Marker::kCircle));
  const std::string s = f.Svg(false);
  // (0,0) at the bottom-left corner of the plot area, (5,5) at its centre.
  EXPECT_NE(s.find("points=\"50.0,110.0 100.0,60.0\""), std::string::npos) << s;
  EXPECT_NE(s.find("points=\"130.0,30.0 150.0,10.0\""), std::string::npos) << s;
  EXPECT_EQ(Count(s, "<polyline"), 2);  // the NaN splits the line
  EXPECT_NE(s.find("<circle cx=\"150.0\" cy=\"110.0\""), std::string::npos);
  EXPECT_EQ(s.find("nan"), std::string::npos);
  // Axis labels with units and tick labels.
  EXPECT_NE(s.find(">x (s)</text>"), std::string::npos);
  EXPECT_NE(s.find(">y (deg)</text>"), std::string::npos);
  EXPECT_NE(s.find(">10</text>"), std::string::npos);
}

TEST(Svg, FittedRangeCoversDataAndIncludes) {
  Figure f("fit", 200, 150, "t");
  Panel* p = f.AddPanel(50, 10, 100, 100);
  p->Polyline({1, 2, 3}, {3.2, 7.9, 5.0}, LineStyle(kBlue));
  p->IncludeY(0);
  const std::string s = f.Svg(false);
  // Nice range [0, 8] on y (0 included), [1, 3] on x: (1, 0) is bottom-left.
  EXPECT_NE(s.find("points=\"50.0,70.0 "), std::string::npos) << s;  // y = 3.2 of 8
  EXPECT_NE(s.find(">8</text>"), std::string::npos);
}

TEST(Svg, CategoriesRunDownwardsOnY) {
  Figure f("cat", 300, 150, "t");
  Panel* p = f.AddPanel(80, 10, 200, 100);
  p->SetYCategories({"first", "second"}, "");
  p->SetX(0, 10, "error (deg)");
  p->Rect(0, -0.25, 4, 0.25, FillStyle(kBlue));
  p->Rect(0, 0.75, 6, 1.25, FillStyle(kOrange));
  const std::string s = f.Svg(false);
  // Category 0 spans pixels 10..60, centred at 35; category 1 centred at 85.
  EXPECT_NE(s.find("<rect x=\"80.0\" y=\"22.5\" width=\"80.0\" height=\"25.0\""), std::string::npos)
      << s;
  EXPECT_NE(s.find("<rect x=\"80.0\" y=\"72.5\" width=\"120.0\" height=\"25.0\""),
            std::string::npos)
      << s;
  EXPECT_NE(s.find(">first</text>"), std::string::npos);
}

TEST(Svg, TitlesAndLabelsAreEscapedAndIdsPrefixed) {
  Figure a("fig a/1", 300, 200, "errors < 5 & \"good\"");
  Panel* p = a.AddPanel(50, 10, 200, 150);
  p->SetTitle("<script>");
  p->Text(1, 1, "S01 & S02");
  p->Polyline({0, 1}, {0, 1}, LineStyle(kBlue));
  const std::string fill = a.Hatch(kVermillion);
  p->Rect(0, 0, 1, 1, FillStyle(fill));
  a.AddLegend("a <b>", LineStyle(kBlue));
  const std::string s = a.Svg(true);
  EXPECT_EQ(s.rfind("<?xml", 0), 0u);
  EXPECT_EQ(s.find("<script>"), std::string::npos);
  EXPECT_NE(s.find("&lt;script&gt;"), std::string::npos);
  EXPECT_NE(s.find("S01 &amp; S02"), std::string::npos);
  EXPECT_NE(s.find("errors &lt; 5 &amp; &quot;good&quot;"), std::string::npos);
  EXPECT_NE(s.find("a &lt;b&gt;"), std::string::npos);
  EXPECT_NE(s.find("id=\"fig_a_1\""), std::string::npos);
  EXPECT_NE(s.find("clip-path=\"url(#fig_a_1-clip-0)\""), std::string::npos);
  EXPECT_EQ(fill, "url(#fig_a_1-hatch-0)");
  EXPECT_NE(s.find("<pattern id=\"fig_a_1-hatch-0\""), std::string::npos);
  // One svg element; the legend row and the drawn title grow the height.
  EXPECT_EQ(Count(s, "<svg"), 1);
  EXPECT_NE(s.find("height=\"248.0\""), std::string::npos) << s.substr(0, 300);
  EXPECT_EQ(Count(Figure("x", 10, 10, "").Svg(false), "<?xml"), 0);
}

TEST(Svg, BandIsOnePolygonPerFiniteRun) {
  Figure f("band", 200, 150, "t");
  Panel* p = f.AddPanel(50, 10, 100, 100);
  p->SetX(0, 4, "");
  p->SetY(0, 4, "");
  p->Band({0, 1, 2, 3, 4}, {0, 1, NAN, 1, 1}, {1, 2, 3, 2, 2}, FillStyle(kVermillion, 0.2));
  const std::string s = f.Svg(false);
  EXPECT_EQ(Count(s, "<polygon"), 2);
  EXPECT_NE(s.find("fill-opacity=\"0.20\""), std::string::npos);
  // First run: upper edge forward, lower edge back.
  EXPECT_NE(s.find("points=\"50.0,85.0 75.0,60.0 75.0,85.0 50.0,110.0\""), std::string::npos) << s;
}

}  // namespace
}  // namespace wc::svg
