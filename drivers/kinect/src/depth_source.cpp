#include "cellguard/kinect/depth_source.hpp"

#include "cellguard/kinect/freenect_source.hpp"
#include "cellguard/kinect/shm_depth_source.hpp"

namespace cellguard::kinect {

std::unique_ptr<DepthSource> make_depth_source(const KinectParams& p, std::string& error) {
  switch (p.source.kind) {
    case SourceKind::kFreenect:
    case SourceKind::kFakenect:
      return std::make_unique<FreenectSource>(p.source);
    case SourceKind::kShm:
      return std::make_unique<ShmDepthSource>(p.source);
    case SourceKind::kSynthetic:
      error = "kinect.source.kind: synthetic: rendered by the simulator (make_cell_depth_source)";
      return nullptr;
  }
  error = "kinect.source.kind: unknown";
  return nullptr;
}

}  // namespace cellguard::kinect
