// People tracks and ground truth on disk as CSV, the files between the
// tracker (`bcm smooth` writes tracks.csv), the simulator (people_gt.csv, see
// WriteObservationsCsv in bcm/simulation/simulator.h) and the evaluation
// (`bcm eval mot`, mot_evaluation.h).
//
// Format: a header line, then one point a line, comma-separated, no quoting.
// The header starts with the columns t,id,x,y (t in s, id an integer, x, y
// in the map frame in m); any further columns follow. The ground truth has
// exactly `t,id,x,y`; the full tracks format written by WriteTracksCsv has
//   t,id,x,y,vx,vy,cov_xx,cov_xy,cov_yy,p_stand,p_sit,p_pickup
// (velocity in m/s, position covariance in m^2, body-behavior
// probabilities). The reader takes any header starting with t,id,x,y, checks
// t, id, x, y strictly and keeps the other cells as text; TrackCsv::States()
// parses the full format.
//
//   TrackCsv gt = ReadTrackCsv("sim/people_gt.csv");        // gt.points
//   TrackCsv tracks = ReadTrackCsv("out/tracks.csv");
//   std::vector<estimation::TrackState> states = tracks.States();      // needs all columns
//   WriteMotChallengeCsv("out/tracks_mot.txt", tracks.points);
#ifndef BCM_EVALUATION_MOT_TRACK_CSV_H_
#define BCM_EVALUATION_MOT_TRACK_CSV_H_

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/people/track.h"
#include "bcm/evaluation/mot/mot_evaluation.h"

namespace bcm::evaluation {

// One row of the full tracks format.
// The columns of the full tracks format, in order.
const std::vector<std::string>& TrackStateColumns();

struct TrackCsv {
  std::string path;
  std::vector<std::string> columns;  // the header, t,id,x,y first
  std::vector<TrackPoint> points;    // one per data row, in file order
  std::vector<std::size_t> lines;    // 1-based line of each point
  // The cells of the columns after t,id,x,y, as text: extra[i][k] is the
  // cell of columns[4 + k] in row i.
  std::vector<std::vector<std::string>> extra;

  // Whether every column of TrackStateColumns() is in the header (any order
  // after t,id,x,y; further columns allowed).
  bool HasStateColumns() const;
  // The rows as estimation::TrackState. Throws ParseError naming path, line, column,
  // value and rule if a column is missing (line 0), a cell is not a finite
  // number, the covariance is not symmetric positive semi-definite
  // (cov_xx, cov_yy >= 0, cov_xy^2 <= cov_xx cov_yy (1 + 1e-9)) or the
  // probabilities are outside [0, 1] or do not sum to 1 within 1e-3.
  std::vector<estimation::TrackState> States() const;
};

// Reads a ground-truth or tracks CSV. Throws InputError for a missing file;
// ParseError (path, line, column, value, rule) for an empty file, a header
// not starting with t,id,x,y or with an empty or repeated column name, a row
// whose cell count differs from the header's, a t, x or y that is not a
// finite number, an id that is not an integer in the int range. A header
// with no rows gives no points. Blank lines are refused (they are not rows).
TrackCsv ReadTrackCsv(const std::string& path);

// Writes the full tracks format (header TrackStateColumns()), rows in the
// given order, numbers with 10 significant digits (t with microseconds).
// Throws InputError, before writing, for a non-finite value, naming the row;
// IoError if the file cannot be written (atomic: temporary file, rename).
void WriteTracksCsv(const std::string& path, const std::vector<estimation::TrackState>& states);

// Writes `points` in the MOTChallenge text format with world coordinates
// (MOT15 3D: `frame,id,bb_left,bb_top,bb_width,bb_height,conf,x,y,z`, no
// header), for tools that read it: frame is the 1-based index of the
// point's time among the sorted distinct times (times within
// time_tolerance_s are one frame), the box fields -1, conf 1, z 0; rows
// sorted by frame, then id. Throws InputError for a non-finite value or a
// negative tolerance; IoError if the file cannot be written.
void WriteMotChallengeCsv(const std::string& path,
                          const std::vector<TrackPoint>& points,
                          double time_tolerance_s = 1e-3);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_MOT_TRACK_CSV_H_
