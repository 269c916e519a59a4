#include "gridlight/stats.h"

#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

namespace gridlight {

std::string RenderStats::two_phase_note() const {
  if (!two_phase) return "";
  if (recomposited) return "re-composited from kept lists";
  if (lists_kept) return "intersection lists kept: " + std::to_string(list_bytes >> 20) + " MiB";
  return "intersection lists need " + std::to_string(list_bytes >> 20) + " MiB, more than the " +
         std::to_string(budget_bytes >> 20) + " MiB budget: transfer-function changes will render in full";
}

std::string RenderStats::to_json() const {
  nlohmann::json j;
  j["device"] = device;
  j["time_ms"] = {{"prepare", t_prepare},         {"grid_setup", t_grid_setup},
                  {"transform", t_transform},     {"view_sort_count", t_sort_count},
                  {"view_sort_allocate", t_sort_allocate}, {"view_sort_fill", t_sort_fill},
                  {"task_order", t_task_order},   {"render", t_render},
                  {"composite", t_composite},     {"total", t_total}};
  j["faces"] = {{"total", faces_total}, {"culled", faces_culled}, {"in_image", faces_in_image}};
  j["face_references"] = face_references;
  j["bucket_ratio"] = bucket_ratio;
  j["largest_task"] = largest_task;
  j["tiles"] = {{"total", tiles}, {"nonempty", tiles_nonempty}};
  j["tile_cost_histogram_log2"] = tile_cost_histogram;
  j["empty_pixels_percent"] = empty_pixels_percent;
  j["depth_complexity"] = depth_complexity;
  j["intersections"] = intersections;
  j["workers"] = workers;
  j["worker_busy_ms_estimated"] = worker_busy_ms;
  j["R_n_ms"] = r_n_ms;
  j["B_n_percent"] = b_n_percent;
  j["list_capacity"] = list_capacity;
  j["tiles_rerendered"] = tiles_rerendered;
  j["bands"] = bands;
  if (bands > 1) j["band_rows"] = band_rows;
  j["batches"] = batches;
  if (batches > 1) {
    j["batch_slots"] = batch_slots;
    j["merge_ms"] = t_merge;
  }
  j["skipped"] = skipped;
  j["warnings"] = warnings;
  if (two_phase)
    j["two_phase"] = {{"note", two_phase_note()}, {"lists_kept", lists_kept},      {"recomposited", recomposited},
                      {"list_bytes", list_bytes},  {"budget_bytes", budget_bytes}, {"store_ms", t_two_phase_store}};
  return j.dump(2) + "\n";
}

std::string RenderStats::to_text() const {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2);
  s << "device: " << device << "\n";
  s << "time (ms): prepare " << t_prepare << " (grid setup " << t_grid_setup << ", kernel builds, uploads); frame: "
    << "transform " << t_transform << ", view sort count " << t_sort_count << " / allocate " << t_sort_allocate
    << " / fill " << t_sort_fill << ", task order " << t_task_order << ", render " << t_render
    << " (composite included), total " << t_total << "\n";
  s << "faces: " << faces_total << " total, " << faces_culled << " culled, " << faces_in_image << " in image\n";
  s << "face references: " << face_references << ", bucket ratio " << bucket_ratio << "\n";
  s << "tiles: " << tiles << " (" << tiles_nonempty << " with faces), largest task " << largest_task << " faces\n";
  s << "tile cost (faces per tile, log2 bins 0,1,2-3,4-7,...):";
  for (auto c : tile_cost_histogram) s << " " << c;
  s << "\n";
  s << "empty pixels: " << empty_pixels_percent << "%, depth complexity " << depth_complexity
    << " intersections per non-empty sample (" << intersections << " in all)\n";
  s << "workers: " << workers << ", busy (ms, estimated from work shares):";
  for (double b : worker_busy_ms) s << " " << b;
  s << ", R_n " << r_n_ms << " ms, B_n " << b_n_percent << "%\n";
  s << "intersection lists: capacity " << list_capacity << ", tiles re-rendered " << tiles_rerendered << "\n";
  if (bands > 1)
    s << "image rendered in " << bands << " bands of " << band_rows
      << " rows (the whole image does not fit the device memory)\n";
  if (batches > 1)
    s << "grid rendered in " << batches << " batches of at most " << batch_slots
      << " face slots, their lists merged in " << t_merge << " ms\n";
  for (auto& k : skipped) s << "skipped: " << k << "\n";
  if (two_phase)
    s << "two-phase: " << two_phase_note() << " (store pass " << t_two_phase_store << " ms, re-composite "
      << t_composite << " ms)\n";
  return s.str();
}

}  // namespace gridlight
