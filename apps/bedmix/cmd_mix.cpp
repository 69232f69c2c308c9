// bedmix mix: the mixing analysis of particle data (LAMMPS/LIGGGHTS dumps, CSV or VTK), frame by frame.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "core/named.hpp"
#include "core/strings.hpp"
#include "io/frame_reader.hpp"
#include "io/mix_files.hpp"
#include "io/results.hpp"
#include "mixing/analysis.hpp"
#include "mixing/fit.hpp"
#include "report.hpp"
#include "terminal_progress.hpp"

namespace bedmix::cli {
namespace {

struct MixArgs {
  std::vector<std::string> files;
  std::string methods = "ah,lacey,nn,nd";
  std::string axes;
  std::string colour = "median";
  std::string cells;
  std::optional<double> cell_size;
  int min_per_cell = 1;
  std::string lacey = "paper";
  int neighbours = 12;
  bool normalise_nn = false;
  std::string d0 = "measured";
  std::string fit = "auto";
  std::string format = "auto";
  std::optional<double> dt;
  std::optional<double> diameter;
  io::VtkArrayNames vtk_arrays;
  bool common_ids = false;
  std::string out;
  bool quiet = false;
};

std::vector<mixing::Method> parse_methods(const std::string& list) {
  std::vector<mixing::Method> out;
  for (std::string_view name : split(list, ',')) {
    if (name.empty()) continue;
    const mixing::Method m = mixing::method_by_name(name, "--methods " + list);
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  if (out.empty()) throw Error("--methods names no method", "--methods " + list, "e.g. --methods ah,lacey,nn,nd");
  return out;
}

std::vector<Axis> parse_axes(const std::string& list) {
  std::vector<Axis> out;
  for (std::string_view name : split(list, ',')) {
    if (name.empty()) continue;
    const auto a = parse_axis(name);
    if (!a) throw Error("unknown axis '" + std::string(name) + "'", "--axes " + list, "axes are x, y and z (z is vertical)");
    if (std::find(out.begin(), out.end(), *a) == out.end()) out.push_back(*a);
  }
  return out;
}

std::array<int, 3> parse_cells(const std::string& text) {
  const auto parts = split(text, ',');
  std::array<int, 3> cells{1, 1, 1};
  if (parts.size() != 3) {
    throw Error("--cells needs three counts NX,NY,NZ", "--cells " + text, "e.g. --cells 10,10,20 (use 1 for an inactive axis)");
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const auto v = parse_int(parts[i]);
    if (!v || *v < 1 || *v > 100000) throw Error("--cells count '" + std::string(parts[i]) + "' is not a count >= 1", "--cells " + text, "e.g. --cells 10,10,20");
    cells[i] = static_cast<int>(*v);
  }
  return cells;
}

void run_mix(const MixArgs& args, const GlobalOptions& global) {
  const bool quiet = args.quiet || global.quiet;
  io::ReaderOptions ropt;
  ropt.format = lookup(io::format_names, args.format, "input format", "--format");
  ropt.dt = args.dt;
  ropt.diameter = args.diameter;
  ropt.allow_changing_ids = args.common_ids;
  ropt.vtk_arrays = args.vtk_arrays;
  if (!args.vtk_arrays.diameter.empty() && !args.vtk_arrays.radius.empty()) {
    throw Error("--diameter-array and --radius-array both given", "--diameter-array, --radius-array", "give one of them");
  }
  if (args.dt && !(*args.dt > 0)) throw Error("--dt must be a positive time step in seconds", "--dt", "e.g. --dt 2e-5");
  if (args.diameter && !(*args.diameter > 0)) throw Error("--diameter must be positive (metres)", "--diameter", "e.g. --diameter 1e-3");

  mixing::AnalysisOptions aopt;
  aopt.methods = parse_methods(args.methods);
  aopt.axes = parse_axes(args.axes);
  aopt.colouring = lookup(mixing::colouring_names, args.colour, "colouring", "--colour");
  if (!args.cells.empty()) aopt.lacey_cells = parse_cells(args.cells);
  if (args.cell_size) {
    if (!(*args.cell_size > 0)) throw Error("--cell-size must be positive (metres)", "--cell-size", "e.g. --cell-size 2.5e-3");
    if (aopt.lacey_cells) throw Error("--cells and --cell-size both given", "--cells, --cell-size", "give one of them");
    aopt.lacey_cell_size = args.cell_size;
  }
  if (args.min_per_cell < 1) throw Error("--min-per-cell must be at least 1", "--min-per-cell", "e.g. --min-per-cell 5");
  aopt.min_per_cell = args.min_per_cell;
  aopt.lacey_variant = lookup(mixing::lacey_variant_names, args.lacey, "Lacey variant", "--lacey");
  if (args.neighbours < 1) throw Error("--neighbours must be at least 1", "--neighbours", "the paper uses 12");
  aopt.neighbours = args.neighbours;
  aopt.normalise_by_colour_fraction = args.normalise_nn;
  aopt.d0 = lookup(mixing::d0_names, args.d0, "d0 choice", "--d0");
  aopt.common_ids = args.common_ids;
  const mixing::FitModel fit_model = lookup(mixing::fit_model_names, args.fit, "fit model", "--fit");

  std::vector<std::filesystem::path> files(args.files.begin(), args.files.end());
  TerminalProgress progress("bedmix mix", !quiet);
  io::MixFilesResult mixed = io::mix_files(files, ropt, aopt, fit_model, &progress);
  const std::filesystem::path out_dir = args.out.empty() ? default_out_dir(mixed.files.front()) : std::filesystem::path(args.out);
  const std::vector<io::FittedCurve>& curves = mixed.curves;
  const std::size_t particles = mixed.particles;

  io::RunInfo info;
  info.command = "mix";
  for (const auto& f : mixed.files) info.inputs.push_back(f.string());
  info.frames = mixed.frames;
  info.particles = particles;
  info.notes = mixed.notes;
  info.options = {{"methods", args.methods}, {"axes", args.axes.empty() ? "all of the data" : args.axes},
                  {"colour", args.colour},   {"cells", args.cells.empty() ? "automatic" : args.cells},
                  {"cell_size", args.cell_size ? fmt::format("{}", *args.cell_size) : ""},
                  {"min_per_cell", std::to_string(args.min_per_cell)}, {"lacey", args.lacey},
                  {"neighbours", std::to_string(args.neighbours)}, {"normalise_nn", args.normalise_nn ? "yes" : "no"},
                  {"d0", args.d0}, {"fit", args.fit}, {"format", args.format},
                  {"dt", args.dt ? fmt::format("{}", *args.dt) : ""},
                  {"diameter", args.diameter ? fmt::format("{}", *args.diameter) : ""},
                  {"id_array", args.vtk_arrays.id}, {"diameter_array", args.vtk_arrays.diameter},
                  {"radius_array", args.vtk_arrays.radius}, {"type_array", args.vtk_arrays.type},
                  {"common_ids", args.common_ids ? "yes" : "no"}};
  const auto warnings = write_outputs(out_dir, info, curves, true);

  fmt::print("bedmix mix: {} frames of {} particles, {:.3g} s to {:.3g} s\n", info.frames, particles,
             curves.empty() || curves[0].time.empty() ? 0.0 : curves[0].time.front(),
             curves.empty() || curves[0].time.empty() ? 0.0 : curves[0].time.back());
  if (!quiet) for (const auto& n : info.notes) fmt::print("  note: {}\n", n);
  fmt::print("\n{}\n", summary_table(curves));
  fmt::print("results in {}/ (mixing.csv, mixing_times.csv, summary.json, plots/)\n", out_dir.string());
  for (const auto& w : warnings) fmt::print(stderr, "bedmix: warning: {}\n", w);
}

}  // namespace

void add_mix_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<MixArgs>();
  CLI::App* cmd = app.add_subcommand(
      "mix",
      "Quantify mixing in particle files (LAMMPS/LIGGGHTS dumps, CSV, VTK) and fit mixing times\n\n"
      "Quantify solids mixing in particle data: mixing index per frame, method and axis, and 95% mixing\n"
      "times from fitted curves. Input: LAMMPS/LIGGGHTS text dumps (one multi-frame file or one file per\n"
      "frame, optionally .gz), CSV (time,id,x,y[,z][,diameter][,type]), VTK XML particle files (.vtp,\n"
      ".vtu, .pvd series, .pvtp/.pvtu pieces: MFiX, Lethe, ParaView) or legacy .vtk (LIGGGHTS\n"
      "dump custom/vtk). Writes mixing.csv, mixing_times.csv, summary.json and plots/ into --out.");
  cmd->add_option("FILE", args->files,
                  "Dump, CSV or VTK files; several files are ordered by their first TIMESTEP (VTK: the .pvd time, "
                  "else the number in the name)")
      ->required();
  cmd->add_option("--methods", args->methods,
                  "Comma list of methods: ah (average_height), lacey, nn (nearest_neighbours), nd "
                  "(neighbour_distance), doucet, dispersion")
      ->capture_default_str();
  cmd->add_option("--axes", args->axes, "Comma list of axes x,y,z (z vertical) [default: every axis of the data]");
  cmd->add_option("--colour", args->colour,
                  "Colouring: median (lower half of the first frame along each axis is white, the paper) or "
                  "type (two particle types of the data)")
      ->capture_default_str();
  cmd->add_option("--cells", args->cells, "Lacey grid NX,NY,NZ spanning the box [default: cells of ~10 particles]");
  cmd->add_option("--cell-size", args->cell_size, "Lacey cell edge in metres (instead of --cells)");
  cmd->add_option("--min-per-cell", args->min_per_cell, "Lacey: ignore cells with fewer particles")->capture_default_str();
  cmd->add_option("--lacey", args->lacey,
                  "Lacey variance: paper (eqs 18-21) or corrected (particle-weighted, S_R^2 = phi(1-phi)(Nc-1)/(N-1))")
      ->capture_default_str();
  cmd->add_option("--neighbours", args->neighbours, "Nearest neighbours per particle (eq 22)")->capture_default_str();
  cmd->add_flag("--normalise-nn", args->normalise_nn,
                "Nearest neighbours: divide by the random-mixture value 2 phi(1-phi) instead of 1/2");
  cmd->add_option("--d0", args->d0,
                  "Neighbour distance d0: paper (4 d_p/pi^2), isotropic (d_p/2 in 3D, 2 d_p/pi in 2D) or measured "
                  "(the first frame's own, so M(0) = 0)")
      ->capture_default_str();
  cmd->add_option("--fit", args->fit,
                  "Mixing-time model: exp (eq 25), osc (eq 27) or auto (osc only where an F-test says it fits better)")
      ->capture_default_str();
  cmd->add_option("--format", args->format, "Input format: auto (from the content), lammps, csv, vtk or vtk-legacy")
      ->capture_default_str();
  cmd->add_option("--dt", args->dt,
                  "Seconds per TIMESTEP, for dumps without ITEM: TIME (VTK files without a time: per step number "
                  "in the file name)");
  cmd->add_option("--diameter", args->diameter, "Particle diameter in metres, for data without radius/diameter");
  cmd->add_option("--id-array", args->vtk_arrays.id,
                  "VTK: the point array of particle ids [default: id, ID, Id, ids, Particle_ID, ...]; @order: the "
                  "points' order (only if every file lists the particles in the same order)");
  cmd->add_option("--diameter-array", args->vtk_arrays.diameter,
                  "VTK: the point array of diameters [default: diameter, Diameter, d, ...]");
  cmd->add_option("--radius-array", args->vtk_arrays.radius, "VTK: the point array of radii [default: radius, Radius, r, ...]");
  cmd->add_option("--type-array", args->vtk_arrays.type, "VTK: the point array of types [default: type, Type, ...]");
  cmd->add_flag("--common-ids", args->common_ids,
                "Accept particles appearing or vanishing: analyse those present in every frame so far");
  cmd->add_option("--out", args->out, "Output folder [default: the input's name + _mixing, here]");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar or notes; only the summary and errors");
  cmd->callback([args, &global] { run_mix(*args, global); });
}

}  // namespace bedmix::cli
