// Downstream use of priortrack::io alone: loads a motion and runs forward kinematics.
#include <cstdio>
#include <exception>

#include "priortrack/body/kinematics.h"
#include "priortrack/io/motion_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: io_consumer MOTION.bvh\n");
    return 2;
  }
  try {
    const priortrack::Motion m = priortrack::load_motion(argv[1]);
    const Eigen::Matrix3Xd p = priortrack::Kinematics(m.skeleton).positions(m.frame(0));
    std::printf("io only: joints %d frames %d\n", m.skeleton.num_joints(), m.num_frames());
    return p.allFinite() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
