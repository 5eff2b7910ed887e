#include "frontends/cli/cli.hpp"

#include <oneapi/tbb/global_control.h>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "engine/io/export.hpp"
#include "engine/print/print.hpp"
#include "ops/registry.hpp"

namespace plushie::cli {

extern const char* const kDemoDesign;

namespace {

constexpr const char* kUsage =
    "usage:\n"
    "  plushie run DESIGN.json --out DIR [options]     replay a design headless and write all its outputs\n"
    "  plushie print DESIGN.json --out DIR [options]   replay a design and write only the printable pattern\n"
    "  plushie demo [--out DIR]                         run the shipped bear example (default DIR: plushie-demo)\n"
    "  plushie --help | --version\n"
    "\n"
    "options:\n"
    "  --threads N         worker threads (default: all cores)\n"
    "  --solver NAME       admm (default: per-triangle stretch limit, held exactly; fast), paper-cycle (the\n"
    "                      paper's cycle, per-edge limit), tension-field (L-BFGS on a penalty, per-triangle)\n"
    "  --page a4|letter    paper size of pattern.pdf (default a4, or the design's print.page)\n"
    "  --allowance CM      seam allowance around each piece (default 0.7)\n"
    "  --units cm|in       units of the labels and the sewing guide (default cm)\n"
    "  --connectors        draw lines between the two sides of each seam on pattern.svg/png\n"
    "  --page-pngs         also write page-N.png, each page of pattern.pdf at 100 dpi\n"
    "\n"
    "outputs in DIR: model.obj, pattern.json, report.json (run, demo) and pattern.pdf, pattern.svg,\n"
    "pattern.png, sewing-guide.txt, sewing-guide.json (run, print, demo)\n"
    "exit codes: 0 success, 2 bad input, 1 other failure\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Request {
  std::string command;
  std::string label;
  std::string title;  // printed on every page: the design's name
  std::filesystem::path out_dir;
  RunOptions run;
  print::PrintOptions print;
  bool page_pngs = false;
};

void report_ops(const std::string& label, const std::vector<OpReport>& reports, std::ostream& err) {
  for (size_t i = 0; i < reports.size(); ++i) {
    const auto& rep = reports[i];
    std::ostringstream line;
    line << std::fixed << std::setprecision(3) << label << ": op " << i << " (" << rep.name << "): "
         << (rep.converged ? "converged" : "did not converge") << " after " << rep.iterations << " fit iterations, "
         << rep.cycles << " cycles, " << std::setprecision(0) << rep.wall_ms << " ms; fit error mean "
         << std::setprecision(3) << rep.error_mean << " cm, max " << rep.error_max << " cm";
    if (rep.input_error_mean >= 0)
      line << " (to the stroke as drawn: mean " << rep.input_error_mean << " cm, max " << rep.input_error_max << " cm)";
    if (!rep.note.empty()) line << "; " << rep.note;
    err << line.str() << '\n';
  }
}

int replay_and_write(const Design& design, Request req, std::ostream& err) {
  const std::string& label = req.label;
  const OperationRegistry registry = ops::default_registry();
  req.run.log = [&](const std::string& line) { err << label << ": " << line << '\n' << std::flush; };
  Replay r;
  std::vector<std::pair<std::string, std::string>> printable;
  try {
    r = replay_design(design, registry, req.run);
    report_ops(label, r.reports, err);
    const print::PrintJob job = print::make_print_job(r.model, req.print, req.title);
    printable = print::printable_files(job);
    if (req.page_pngs)
      for (size_t p = 0; p < job.layout.pages.size(); ++p)
        printable.emplace_back("page-" + std::to_string(p + 1) + ".png", print::render_page_png(job, int(p), 100.0));
    err << label << ": printable pattern: " << job.pieces.size() << " pieces on " << job.layout.pages.size() << " "
        << job.layout.format.name << " pages, seam allowance " << print::format_length(req.print.allowance, req.print.units)
        << ", about " << std::lround(job.plan.minutes) << " min to sew\n";
  } catch (const InputError& e) {
    err << label << ": " << e.what() << '\n';
    return 2;
  } catch (const NumericalError& e) {
    err << label << ": " << e.what() << '\n';
    return 1;
  }
  try {
    if (req.command == "print") write_files_atomically(req.out_dir, printable);
    else write_outputs(req.out_dir, r.model, r.reports, std::move(printable));
  } catch (const std::exception& e) {
    err << label << ": " << e.what() << '\n';
    return 1;
  }
  err << label << ": wrote " << r.model.mesh.num_vertices() << " vertices, " << r.model.pattern.patches.size()
      << " patches to " << req.out_dir.string() << '\n';
  return 0;
}

double parse_allowance(const std::string& v) {
  try {
    size_t used = 0;
    const double a = std::stod(v, &used);
    if (used == v.size() && std::isfinite(a) && a >= 0 && a <= print::kMaxAllowance) return a;
  } catch (const std::exception&) {
  }
  throw UsageError("--allowance needs a length in cm from 0 to " + std::to_string(int(print::kMaxAllowance)) + ", not \"" + v + "\"");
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
    Request req;
    req.command = cmd;
    size_t i = 1;
    if (cmd == "run" || cmd == "print") {
      if (args.size() < 2 || args[1].rfind("--", 0) == 0) throw UsageError(cmd + " needs a design file");
      design_path = args[1];
      i = 2;
    } else if (cmd != "demo") {
      throw UsageError("unknown command \"" + cmd + "\"");
    }
    // Print options from the command line override the design's; remember which were given.
    std::optional<print::PageSize> page;
    std::optional<print::Units> units;
    std::optional<double> allowance;
    bool connectors = false;
    for (; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
        return args[++i];
      };
      if (a == "--out") out_dir = value();
      else if (a == "--threads" && cmd != "demo") {
        const std::string& v = value();
        try {
          size_t used = 0;
          threads = std::stoi(v, &used);
          if (used != v.size() || threads < 1 || threads > 1024) throw std::invalid_argument(v);
        } catch (const std::exception&) {
          throw UsageError("--threads needs a whole number from 1 to 1024, not \"" + v + "\"");
        }
      } else if (a == "--solver" && cmd != "demo") {
        try {
          req.run.solver = solver_kind_from_name(value());
        } catch (const InputError& e) {
          throw UsageError(e.what());
        }
      } else if (a == "--page") {
        const std::string& v = value();
        if (v == "a4" || v == "A4") page = print::PageSize::A4;
        else if (v == "letter" || v == "Letter") page = print::PageSize::Letter;
        else throw UsageError("--page needs a4 or letter, not \"" + v + "\"");
      } else if (a == "--units") {
        const std::string& v = value();
        if (v == "cm") units = print::Units::Cm;
        else if (v == "in") units = print::Units::Inch;
        else throw UsageError("--units needs cm or in, not \"" + v + "\"");
      } else if (a == "--allowance") allowance = parse_allowance(value());
      else if (a == "--connectors") connectors = true;
      else if (a == "--page-pngs") req.page_pngs = true;
      else throw UsageError("unknown option \"" + a + "\"");
    }
    if (cmd != "demo" && out_dir.empty()) throw UsageError(cmd + " needs --out DIR");
    if (out_dir.empty()) out_dir = "plushie-demo";
    req.out_dir = out_dir;

    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

    req.title = cmd == "demo" ? "bear" : std::filesystem::path(design_path).stem().string();
    const std::string shown = cmd == "demo" ? "demo (examples/bear-cub.json)" : design_path;
    {
      std::error_code ec;
      if (std::filesystem::exists(out_dir, ec) && !std::filesystem::is_directory(out_dir, ec)) {
        err << shown << ": --out " << out_dir << ": exists and is not a folder\n";
        return 2;
      }
      // Found out before the replay, not after minutes of it: the folder, or the nearest existing folder
      // above it (where it would be created), must be writable.
      std::filesystem::path probe = std::filesystem::absolute(out_dir, ec);
      while (!probe.empty() && !std::filesystem::exists(probe, ec) && probe != probe.parent_path()) probe = probe.parent_path();
      if (!probe.empty() && ::access(probe.c_str(), W_OK | X_OK) != 0) {
        err << shown << ": --out " << out_dir << ": cannot write into " << probe.string() << " (" << std::strerror(errno) << ")\n";
        return 2;
      }
    }
    Design design;
    try {
      design = cmd == "demo" ? parse_design(kDemoDesign) : load_design_file(design_path);
      req.print = print::read_print_options(design.print, "$.print");
    } catch (const InputError& e) {
      err << shown << ": " << e.what() << '\n';
      return 2;
    }
    if (page) req.print.page = *page;
    if (units) req.print.units = *units;
    if (allowance) req.print.allowance = *allowance;
    if (connectors) req.print.connectors = true;
    req.label = shown;
    return replay_and_write(design, std::move(req), err);
  } catch (const UsageError& e) {
    err << "plushie: " << e.what() << "\n\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    err << "plushie: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace plushie::cli
