#include "frontends/cli/cli.hpp"

#include <oneapi/tbb/global_control.h>

#include <filesystem>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "engine/io/export.hpp"
#include "ops/registry.hpp"

namespace plushie::cli {

extern const char* const kDemoDesign;

namespace {

constexpr const char* kUsage =
    "usage:\n"
    "  plushie run DESIGN.json --out DIR [--threads N] [--solver NAME]\n"
    "                                                    replay a design headless and write its outputs\n"
    "  plushie demo [--out DIR]                          run the shipped bear example (default DIR: plushie-demo)\n"
    "  plushie --help | --version\n"
    "\n"
    "solvers: paper-cycle (default: the paper's cycle), tension-field (L-BFGS, per-triangle stretch limit)\n"
    "outputs in DIR: model.obj, pattern.json, pattern.svg, report.json\n"
    "exit codes: 0 success, 2 bad input, 1 other failure\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int replay_and_write(const Design& design, const std::string& label, const std::filesystem::path& out_dir,
                     RunOptions options, std::ostream& err) {
  const OperationRegistry registry = ops::default_registry();
  options.log = [&](const std::string& line) { err << label << ": " << line << '\n' << std::flush; };
  Replay r;
  try {
    r = replay_design(design, registry, options);
  } catch (const InputError& e) {
    err << label << ": " << e.what() << '\n';
    return 2;
  } catch (const NumericalError& e) {
    err << label << ": " << e.what() << '\n';
    return 1;
  }
  for (size_t i = 0; i < r.reports.size(); ++i) {
    const auto& rep = r.reports[i];
    std::ostringstream line;
    line << std::fixed << std::setprecision(3) << label << ": op " << i << " (" << rep.name << "): "
         << (rep.converged ? "converged" : "did not converge") << " after " << rep.iterations << " fit iterations, "
         << rep.cycles << " cycles, " << std::setprecision(0) << rep.wall_ms << " ms; fit error mean "
         << std::setprecision(3) << rep.error_mean << " cm, max " << rep.error_max << " cm";
    if (!rep.note.empty()) line << "; " << rep.note;
    err << line.str() << '\n';
  }
  try {
    write_outputs(out_dir, r.model, r.reports);
  } catch (const std::exception& e) {
    err << label << ": " << e.what() << '\n';
    return 1;
  }
  err << label << ": wrote " << r.model.mesh.num_vertices() << " vertices, " << r.model.pattern.patches.size()
      << " patches to " << out_dir.string() << '\n';
  return 0;
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    if (args.empty()) throw UsageError("no command given");
    const std::string& cmd = args[0];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      out << kUsage;
      return 0;
    }
    if (cmd == "--version") {
      out << "plushie " << PLUSHIE_VERSION << '\n';
      return 0;
    }
    std::string design_path, out_dir;
    int threads = 0;
    RunOptions options;
    size_t i = 1;
    if (cmd == "run") {
      if (args.size() < 2 || args[1].rfind("--", 0) == 0) throw UsageError("run needs a design file");
      design_path = args[1];
      i = 2;
    } else if (cmd != "demo") {
      throw UsageError("unknown command \"" + cmd + "\"");
    }
    for (; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
        return args[++i];
      };
      if (a == "--out") out_dir = value();
      else if (a == "--threads" && cmd == "run") {
        const std::string& v = value();
        try {
          size_t used = 0;
          threads = std::stoi(v, &used);
          if (used != v.size() || threads < 1 || threads > 1024) throw std::invalid_argument(v);
        } catch (const std::exception&) {
          throw UsageError("--threads needs a whole number from 1 to 1024, not \"" + v + "\"");
        }
      } else if (a == "--solver" && cmd == "run") {
        try {
          options.solver = solver_kind_from_name(value());
        } catch (const InputError& e) {
          throw UsageError(e.what());
        }
      } else throw UsageError("unknown option \"" + a + "\"");
    }
    if (cmd == "run" && out_dir.empty()) throw UsageError("run needs --out DIR");
    if (out_dir.empty()) out_dir = "plushie-demo";

    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

    const std::string label = cmd == "run" ? design_path : "demo (examples/bear.json)";
    {
      std::error_code ec;
      if (std::filesystem::exists(out_dir, ec) && !std::filesystem::is_directory(out_dir, ec)) {
        err << label << ": --out " << out_dir << ": exists and is not a folder\n";
        return 2;
      }
    }
    Design design;
    try {
      design = cmd == "run" ? load_design_file(design_path) : parse_design(kDemoDesign);
    } catch (const InputError& e) {
      err << label << ": " << e.what() << '\n';
      return 2;
    }
    return replay_and_write(design, label, out_dir, options, err);
  } catch (const UsageError& e) {
    err << "plushie: " << e.what() << "\n\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    err << "plushie: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace plushie::cli
