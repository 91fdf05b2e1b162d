// The "octomap" belief backend: an octomap::OcTree at the map resolution; every LiDAR ray is
// inserted as a ray (log-odds free updates along the cells the sensor's walk crossed, an occupied
// update at its end when it hit an obstacle) and the tree is projected to the 2D grid that
// planning reads. OctoMap stays behind BeliefBackend: none of
// its types leave this file pair.
#ifndef HELM_SERVICES_MAPPING_OCTOMAP_BACKEND_H_
#define HELM_SERVICES_MAPPING_OCTOMAP_BACKEND_H_

#include <memory>

#include "services/mapping/belief_backend.h"

namespace helm {

std::unique_ptr<BeliefBackend> CreateOctomapBackend(const Grid& frame);

}  // namespace helm

#endif  // HELM_SERVICES_MAPPING_OCTOMAP_BACKEND_H_
