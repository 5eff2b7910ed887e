#pragma once
// The headless command line (docs/interface.md, the outside contract):
// `plushie run DESIGN.json --out DIR [--threads N] [--solver NAME]`,
// `plushie demo [--out DIR]`, `--help`, `--version`. Kept apart from main() so tests call it directly.
#include <iosfwd>
#include <string>
#include <vector>

namespace plushie::cli {

// Exit codes: 0 success, 2 bad input (one line on err naming file, op and problem), 1 anything else.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace plushie::cli
