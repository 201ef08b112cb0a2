// msh_v4_from_22: an MSH 2.2 model rebuilt as a 4.1 one, for msh_emit's
// 4.x output of a 2.2 input.
//
// msh_v4_from_22(model, points)
//   model  : a 2.2 model from read_msh (version_major 2, elements loaded).
//   points : current node positions, indexed like the model's node blocks.
//   Returns a 4.1 model with the same binary mode whose $Entities are
//   rebuilt from the elementary tags: physical tags from the physical tags of
//   their elements, bounding box from their nodes (a point's: its node), no
//   boundary lists; elements without an elementary tag go to a fresh one per
//   dimension. Repeated element lines (one per physical group) are merged,
//   partition tags dropped. Each node goes to the entity $ParametricNodes
//   gave it, else to the lowest-dimensional entity using it, else to the
//   first entity of highest dimension. Other sections keep their order, with
//   $PhysicalNames moved to the front (4.x wants them before $Entities).
//   Does not throw. Cost O(model size + nodes log entities).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hexframe/io/msh_model.h"

namespace hexframe {

MshModel msh_v4_from_22(const MshModel& model, const std::vector<Eigen::Vector3d>& points);

}  // namespace hexframe
