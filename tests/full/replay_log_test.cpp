// RUN_DIR/replay.csv, what `exorehab render` replays a walk from: the configurations read back
// bit-exact, sampled every period with the last tick kept, bad files refused with their line;
// and, against MuJoCo's own forward kinematics, that the saved configurations are the plant's:
// the whole-body CoM they give is the simulator's CoM logged at the same tick.
#include "exorehab/io/replay_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "exorehab/model/mjcf.hpp"

namespace exorehab::io {
namespace {

namespace fs = std::filesystem;

fs::path temporaryFile(const std::string& name) {
  return fs::temp_directory_path() / ("exorehab_replay_" + std::to_string(::getpid()) + name);
}

// Ticks of 1 ms whose configuration entries are distinct, not round in decimal.
sim::WalkResult fakeWalk(int ticks) {
  sim::WalkResult result;
  for (int k = 0; k < ticks; ++k) {
    sim::TickRow row;
    row.log.time = 0.001 * k;
    for (int i = 0; i < sim::kPlantConfigurationSize; ++i) {
      row.q_truth[i] = std::sqrt(2.0 + k) / (3.0 + i);
    }
    result.rows.push_back(row);
  }
  return result;
}

TEST(ReplayLog, ReadsBackBitExactEveryPeriodAndTheLastTick) {
  const sim::WalkResult walk = fakeWalk(23);
  const fs::path path = temporaryFile("exact.csv");
  writeReplayFile(walk, path.string(), 0.005);
  const ReplayTrajectory replay = readReplayFile(path.string());
  // Ticks 0, 5, 10, 15, 20 (every 5 ms) and 22 (the last).
  const std::vector<int> expected{0, 5, 10, 15, 20, 22};
  ASSERT_EQ(replay.time.size(), expected.size());
  for (std::size_t s = 0; s < expected.size(); ++s) {
    const sim::TickRow& row = walk.rows[static_cast<std::size_t>(expected[s])];
    EXPECT_EQ(replay.time[s], row.log.time);
    EXPECT_EQ(replay.configuration[s], row.q_truth) << "sample " << s;
  }
  EXPECT_EQ(replay.sampleAt(-1.0), 0u);
  EXPECT_EQ(replay.sampleAt(0.0049), 0u);
  EXPECT_EQ(replay.sampleAt(0.005), 1u);
  EXPECT_EQ(replay.sampleAt(1.0), expected.size() - 1);
  fs::remove(path);
}

TEST(ReplayLog, RefusesBadFilesNamingTheLine) {
  const fs::path path = temporaryFile("bad.csv");
  writeReplayFile(fakeWalk(3), path.string(), 0.001);
  std::ifstream in(path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  in.close();
  const auto expectRefused = [&path](const std::string& text, const std::string& message) {
    std::ofstream(path) << text;
    try {
      readReplayFile(path.string());
      ADD_FAILURE() << "accepted: " << message;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expectRefused("time,x\n" + first + "\n", ":1: the header");
  expectRefused(header + "\n" + first + ",7\n", ":2: expected 20 finite numbers");
  expectRefused(header + "\n" + first + "\n" + first + "\n", ":3: times must increase");
  expectRefused(header + "\n", "has no row");
  EXPECT_THROW(writeReplayFile(sim::WalkResult{}, path.string()), std::invalid_argument);
  fs::remove(path);
  EXPECT_THROW(readReplayFile(path.string()), std::runtime_error);
}

// A short walk's saved configurations, put through MuJoCo's kinematics on the plant's model,
// give the CoM the simulator logged (com_truth) at the same ticks: the replay shows the plant.
TEST(ReplayLog, SavedConfigurationsGiveTheSimulatorsCom) {
  sim::WalkSetup setup;
  setup.gait.footsteps.steps = 2;
  const sim::WalkResult walk = sim::runWalk(setup);
  const fs::path path = temporaryFile("walk.csv");
  writeReplayFile(walk, path.string());
  const ReplayTrajectory replay = readReplayFile(path.string());
  fs::remove(path);
  ASSERT_GT(replay.time.size(), 100u);
  model::MjModelPtr plant = model::loadMjcfString(model::generateMjcf(setup.plant_model));
  mjData* data = mj_makeData(plant.get());
  const int pelvis = mj_name2id(plant.get(), mjOBJ_BODY, "pelvis");
  std::size_t tick = 0;
  double largest_error = 0.0;
  for (std::size_t s = 0; s < replay.time.size(); ++s) {
    while (walk.rows[tick].log.time < replay.time[s]) ++tick;
    for (int i = 0; i < sim::kPlantConfigurationSize; ++i)
      data->qpos[i] = replay.configuration[s][i];
    mj_kinematics(plant.get(), data);
    mj_comPos(plant.get(), data);
    const Eigen::Vector3d com(data->subtree_com[3 * pelvis], data->subtree_com[3 * pelvis + 1],
                              data->subtree_com[3 * pelvis + 2]);
    largest_error = std::max(largest_error, (com - walk.rows[tick].com_truth).norm());
  }
  mj_deleteData(data);
  EXPECT_LT(largest_error, 1e-9) << "the saved configurations are not the plant's";
}

}  // namespace
}  // namespace exorehab::io
