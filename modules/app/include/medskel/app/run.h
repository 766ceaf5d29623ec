#pragma once
// The application under the command-line tools: one run of the stages on a mesh into an output
// folder (or, for stage 1 alone, one file) with its report.json, and batches of such runs with
// resume, shards and summary.csv. medskel_pipeline, medskel_curve_skeleton,
// medskel_surface_skeleton and medskel_medial_axis are thin wrappers over these calls.
#include <string>
#include <vector>

#include "medskel/app/report.h"
#include "medskel/config/batch.h"
#include "medskel/config/config.h"
#include "medskel/pipeline/pipeline.h"

namespace medskel {
namespace app {

/** How one run is carried out and reported. */
struct RunSettings {
  std::string tool = "medskel_pipeline";  ///< names the tool in report.json and in warnings
  std::string version = "unknown";
  PipelineStage last_stage = PipelineStage::CurveSkeleton;
  bool quiet = false;  ///< no stage lines, no progress
  std::vector<std::string>
      exports;  ///< formats of medskel/io/skeleton_export.h (curve skeleton runs)
  std::vector<std::string> command_line;  ///< recorded in report.json
  /// Stage 1 alone into one file: the medial points go to this path and the report to
  /// `report_path`; nothing else is written or removed. Empty: the folder layout of the
  /// pipeline (medial_points.ply, surface_skeleton.ply, ... and report.json in OUT_DIR).
  std::string medial_points_path;
  std::string report_path;
};

/** Runs the stages up to settings.last_stage on `input` and writes the outputs into `out_dir`
 *  (made only when there is something to write; a previous run's files are removed first);
 *  report.json is written last, atomically, so its presence marks a complete run. Warnings go
 *  to stderr as "<tool>: warning: ..." and into the report. Pictures are drawn when
 *  config.render is set and the run reaches the curve skeleton. Throws medskel::Error naming the
 *  input on failure. */
ReportSummary runItem(const std::string& input, const std::string& out_dir,
                      const PipelineConfig& config, const RunSettings& settings);

/** Every file a run may leave in its output folder (report.json first). */
const std::vector<std::string>& outputFiles();

/** Removes every file of outputFiles() from `dir` (report.json first) and the temporary files
 *  of a killed run; nothing else. Throws medskel::Error if one cannot be removed. */
void clearOutputs(const std::string& dir);

/** The output folder name of a batch input: its file stem with anything but letters, digits and
 *  ". _ + -" replaced by '_', and '_' put before a name that starts with '.' or is empty. */
std::string folderNameOf(const std::string& input);

/** Output folders of batch items in manifest order: folderNameOf, and "-2", "-3", ... for the
 *  second, third, ... input with the same name. */
std::vector<std::string> batchFolders(const std::vector<BatchItem>& items);

/** The hash of an effective configuration (every parameter and the exports): a batch re-run
 *  redoes an item whose hash differs from its report's. */
std::string configSha256(const PipelineConfig& config, const std::vector<std::string>& exports);

struct BatchSettings {
  bool force = false;         ///< redo items whose outputs are complete and unchanged
  int shard = 1, shards = 1;  ///< run only the items i with i % shards == shard - 1
};

/** Runs every item of a manifest or a folder of meshes (`source`) into `root`/<folder>/, past
 *  failures (each leaves error.txt), appending one row per item to `root`/summary.csv. An item
 *  is skipped only when its report says ok for the same input bytes and configuration. Returns
 *  the exit status: 0 when no item failed, 1 otherwise. */
int runBatch(const std::string& source, const std::string& root, const PipelineConfig& base,
             const RunSettings& settings, const BatchSettings& batch);

/** Creates `dir` and its parents; throws medskel::Error naming it on failure. */
void makeDirectories(const std::string& dir);

}  // namespace app
}  // namespace medskel
