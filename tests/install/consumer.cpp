// Downstream use of an installed priortrack: prints the joint count and the head height.
#include <cstdio>
#include <exception>

#include "priortrack/body/kinematics.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/track/synth.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer MOTION.bvh\n");
    return 2;
  }
  try {
    const priortrack::Motion m = priortrack::load_motion(argv[1]);
    const priortrack::Kinematics k(m.skeleton);
    const Eigen::Matrix3Xd p = k.positions(m.frame(0));
    priortrack::SynthOptions so;
    so.joints = "all";
    const priortrack::ObservationSequence obs = priortrack::synthesize_observations(m, so);
    std::printf("joints %d frames %d observed %d\n", m.skeleton.num_joints(), m.num_frames(), obs.num_frames());
    return p.allFinite() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
