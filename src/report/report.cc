// WriteReport: loads a run's outputs (report_data.h), draws every section
// (report_sections.h) and writes one self-contained HTML file (inline SVG and
// CSS; a Content-Security-Policy forbids loading anything) plus, optionally,
// each figure as its own SVG.
#include <filesystem>

#include "wristcompass/internal/atomic_file.h"
#include "report/report_data.h"
#include "report/report_sections.h"
#include "wristcompass/report.h"

namespace wc {
namespace {

// The whole page, section by section; `videos_plotted` gets how many videos
// have a figure.
std::string RenderPage(const ReportData& d, const ReportInputs& in, const ReportOptions& opt,
                       FigureSink* figures, int* videos_plotted) {
  std::string h = PageHead(opt.title) + Introduction(d.eval, opt.title);
  h += SummarySection(d);
  h += TeaserSection(d, figures);
  h += AblationSection(d, figures);
  h += ParticipantSection(d, figures);
  h += ActivitySection(d, figures);
  h += FailureSection(d, opt.decoupling, figures);
  h += TrainingSection(d, figures);
  h += UncertaintySection(d, figures);
  h += VideoSection(d, opt.max_videos, figures, videos_plotted);
  h += ProvenanceSection(d, in.command_line, opt.decoupling);
  h += "</body></html>\n";
  return h;
}

// Each figure as a standalone SVG in `dir` (created if need be); `paths` gets
// the files written.
bool WriteStandaloneSvgs(const std::string& dir, const FigureSink& figures,
                         std::vector<std::string>* paths, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    *error = dir + ": cannot create directory: " + ec.message();
    return false;
  }
  for (const auto& [name, text] : figures.standalone()) {
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (!WriteFileAtomic(path, text, error)) return false;
    paths->push_back(path);
  }
  return true;
}

}  // namespace

bool WriteReport(const ReportInputs& in, const ReportOptions& opt, ReportSummary* summary,
                 std::string* error) {
  *summary = ReportSummary();
  ReportData d;
  if (!LoadReportData(in, opt.decoupling, &d, error)) return false;
  summary->thresholds = d.thresholds;
  if (d.worst) {
    summary->worst_video = d.worst->video;
    summary->decoupling_stretches = static_cast<int>(d.stretches.size());
  }
  summary->has_uncertainty = d.has_uncertainty;
  summary->uncertainty = d.uncertainty;

  FigureSink figures;
  const std::string html = RenderPage(d, in, opt, &figures, &summary->videos_plotted);
  summary->figures = static_cast<int>(figures.ids().size());
  summary->figure_ids = figures.ids();
  if (!WriteFileAtomic(opt.html_path, html, error)) return false;
  return opt.svg_dir.empty() ||
         WriteStandaloneSvgs(opt.svg_dir, figures, &summary->svg_files, error);
}

}  // namespace wc
