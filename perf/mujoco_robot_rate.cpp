// MuJoCo's kinematics and collision on a robot description, as the peer of `declash check` on the same
// description (issue 14): random configurations within the hinge ranges (qpos0 elsewhere), then
// mj_kinematics + mj_collision per configuration on one thread, timed; prints configurations per second.
// MuJoCo tests the description's own contact pairs and contype/conaffinity filter, declash the pairs it
// reads from the same file (io/robot/mjcf_reader.hpp), so the two do comparable work per frame.
//
//   declash_mujoco_robot_rate SCENE.xml [INCLUDED.xml ...] [--configurations N]
// Included files (e.g. Menagerie's g1_mjx.xml) are named so that they are made loadable too.

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/mujoco_222.hpp"

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  long configurations = 100000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--configurations" && i + 1 < argc) configurations = std::atol(argv[++i]);
    else files.emplace_back(a);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s SCENE.xml [INCLUDED.xml ...] [--configurations N]\n", argv[0]);
    return 64;
  }
  // a loadable copy beside each other, as the files include one another by name
  const fs::path dir = fs::temp_directory_path() / ("declash_mujoco_rate_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const fs::path& f : files) std::ofstream(dir / f.filename()) << declash::test::for_mujoco_222(read_text(f));
  char error[1000] = "";
  mjModel* m = mj_loadXML((dir / files[0].filename()).string().c_str(), nullptr, error, sizeof error);
  fs::remove_all(dir);
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo %s cannot load %s: %s\n", mj_versionString(), files[0].c_str(), error);
    return 65;
  }
  mjData* d = mj_makeData(m);
  // the configurations first, so the timed loop is kinematics and collision alone
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long kept = std::min<long>(configurations, 4096);
  std::vector<double> qpos(static_cast<std::size_t>(kept) * static_cast<std::size_t>(m->nq));
  for (long c = 0; c < kept; ++c) {
    double* q = qpos.data() + c * m->nq;
    mju_copy(q, m->qpos0, m->nq);
    for (int j = 0; j < m->njnt; ++j)
      if (m->jnt_type[j] == mjJNT_HINGE) {
        const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
        q[m->jnt_qposadr[j]] = lo + (hi - lo) * unit(rng);
      }
  }
  long contacts = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long c = 0; c < configurations; ++c) {
    mju_copy(d->qpos, qpos.data() + (c % kept) * m->nq, m->nq);
    mj_kinematics(m, d);
    mj_collision(m, d);
    contacts += d->ncon;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("MuJoCo %s, %s: %d bodies, %d geoms, %d explicit pairs, %ld configurations in %.3f s on 1 thread: "
              "%.0f configurations/s (%.2f contacts each)\n",
              mj_versionString(), files[0].filename().c_str(), m->nbody, m->ngeom, m->npair, configurations, seconds,
              static_cast<double>(configurations) / seconds, static_cast<double>(contacts) / static_cast<double>(configurations));
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
