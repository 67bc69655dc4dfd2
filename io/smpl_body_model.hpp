#pragma once
// A body-model file of the SMPL family (the .npz the models are distributed as: v_template [V,3],
// shapedirs [V,3,B], J_regressor [J,V], kintree_table [2,J]) reduced to what bone offsets need: the
// regressed rest joints and their shape directions, J_regressor applied once at load.

#include <string>
#include <vector>

namespace declash::io {

struct SmplBodyModel {
  std::string path;
  int shape_count = 0;               // B
  std::vector<double> joints;        // [24*3] rest joints of the template
  std::vector<double> joint_dirs;    // [24*3*B] d joint / d beta
  bool hands_from_model = true;      // false: the model's joints 22, 23 are fingers; hands use mean offsets
};

// Throws Error(missing_input) or Error(bad_data) naming the file and key.
SmplBodyModel load_smpl_body_model(const std::string& path);

// Rest local offsets [24*3] (joint minus parent; the root's is its rest position) for these betas
// (the first min(betas, B) are used).
std::vector<float> smpl_offsets(const SmplBodyModel& model, const std::vector<double>& betas);

}  // namespace declash::io
