#pragma once
// `justask report`: one self-contained HTML page (inline CSS and SVG, no scripts, no external
// files) with the results tables of an experiments folder and the plots of the paper:
// success rate against ask percentage for MC and ASA (Figure 4), success rate against answer
// noise, and validation curves of the training runs found in the folder.

#include <string>

namespace justask::train {

/// Reads every results JSON (files with an "experiment" key) and every training run
/// (folders with log.csv) under `resultsDir` and returns the HTML page. Throws IoError when the
/// folder does not exist, FormatError naming a malformed results file, InvalidArgument when
/// nothing reportable is found.
std::string renderReport(const std::string& resultsDir, const std::string& title = "justask results");

}  // namespace justask::train
