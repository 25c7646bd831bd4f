// The report's HTML, one function per part of the page, each drawn from the
// loaded data (report_data.h) alone. A section's figures go through a
// FigureSink, which keeps each as a standalone SVG too.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "report/report_data.h"
#include "report/svg.h"
#include "wristcompass/report.h"

namespace wc {

// The figures of a page, in the order drawn.
class FigureSink {
 public:
  // "<figure>" and `f` inline (the caller adds the caption and closes the
  // figure); `f` as a standalone SVG is kept under the file name `file`.
  std::string Emit(const svg::Figure& f, const std::string& file);
  const std::vector<std::string>& ids() const { return ids_; }
  // (file name, SVG text) of every figure.
  const std::vector<std::pair<std::string, std::string>>& standalone() const { return standalone_; }

 private:
  std::vector<std::string> ids_;
  std::vector<std::pair<std::string, std::string>> standalone_;
};

// From the doctype to <body>: the Content-Security-Policy, the title, the CSS.
std::string PageHead(const std::string& title);
// The heading, the headline numbers and the table of contents.
std::string Introduction(const EvalReport& eval, const std::string& title);
// The headline tables, then the notes gathered while loading.
std::string SummarySection(const ReportData& d);
// Teaser (b), (c): the representative video.
std::string TeaserSection(const ReportData& d, FigureSink* figures);
// Fig. 3 and Table 1 (and supplement A's folds), when an ablation was given.
std::string AblationSection(const ReportData& d, FigureSink* figures);
// Fig. 4 and its table.
std::string ParticipantSection(const ReportData& d, FigureSink* figures);
// Fig. 5 and its table.
std::string ActivitySection(const ReportData& d, FigureSink* figures);
// Supplement D: the worst video's decoupling stretches, and the decoupled
// time of every activity.
std::string FailureSection(const ReportData& d, const DecouplingParams& params,
                           FigureSink* figures);
// The learning curves of the given `train --json` summaries, and a table.
std::string TrainingSection(const ReportData& d, FigureSink* figures);
// Spread against error, when the predictions carry a spread.
std::string UncertaintySection(const ReportData& d, FigureSink* figures);
// One figure per video (at most `max_videos` of them when it is positive;
// `shown` gets how many) and the per-video table.
std::string VideoSection(const ReportData& d, int max_videos, FigureSink* figures, int* shown);
// The version, the command line, the configuration and the input files.
std::string ProvenanceSection(const ReportData& d, const std::string& command_line,
                              const DecouplingParams& params);

}  // namespace wc
