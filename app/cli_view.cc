// `skein view`: the browser viewer of a run folder (viewer.html) or the dashboard of a sweep folder
// (index.html and a viewer per kept run); view/viewer.h, docs/viewer.md.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli.h"
#include "view/viewer.h"

namespace skein::cli {

void add_view(CLI::App& app, ViewCommand& c) {
  auto* v = app.add_subcommand(
      "view",
      "A self-contained page to look at a run in the browser (RUN/viewer.html: the obstacles' "
      "meshes, vehicles, trails, plans and hover boxes per tick, kicks, crashes, a time slider, "
      "orbit/top/side cameras, a per-vehicle table), or the dashboard of a sweep folder "
      "(SWEEP/index.html: rates with their intervals, clearance and target-time distributions, a "
      "viewer per kept run). Opens from disk, fetches nothing (docs/viewer.md)");
  c.cmd = v;
  v->add_option("FOLDER", c.folder,
                "A run folder (skein run --out DIR) or a sweep folder (skein sweep --out DIR)")
      ->required();
  v->add_option("--out", c.out,
                "The page to write (default FOLDER/viewer.html, or FOLDER/index.html for a sweep)");
}

int view_main(const ViewCommand& c) {
  if (view::is_sweep_folder(c.folder)) {
    const view::DashboardInfo d = view::write_sweep_dashboard(c.folder, c.out);
    for (const auto& r : d.run_viewers)
      std::printf("%s (%.1f MB)\n", r.file.string().c_str(), static_cast<double>(r.bytes) / 1e6);
    std::printf("%s: %zu rows, %zu kept run(s) linked\n", d.file.string().c_str(), d.groups,
                d.run_viewers.size());
    return 0;
  }
  const view::ViewerInfo r = view::write_run_viewer(c.folder, c.out);
  std::printf(
      "%s (%.1f MB): %d vehicles, %d obstacles, %.2f-%.2f s, %zu plans, %d crash(es), %d "
      "collision(s), %d kick(s)\n",
      r.file.string().c_str(), static_cast<double>(r.bytes) / 1e6, r.vehicles, r.obstacles,
      r.t_begin_s, r.t_end_s, r.plans, r.crashes, r.collisions, r.kicks);
  return 0;
}

}  // namespace skein::cli
