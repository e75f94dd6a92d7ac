// SIGINT and SIGTERM: no partial file, no temporary left, a non-zero exit,
// and an existing output never replaced.
#include "ident/support/internal/interrupt.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "ident/support/internal/atomic_file.h"
#include "tests/test_support.h"

extern char** environ;

namespace ident {
namespace {

namespace fs = std::filesystem;

// A child that writes part of a file, then gets the signal.
int ExitCodeOfWriterInterruptedBy(int signal, const std::string& path) {
  const pid_t pid = fork();
  if (pid == 0) {
    InstallInterruptHandler("writer");
    AtomicFileWriter file(path);
    file.stream() << "half of a file" << std::flush;
    raise(signal);
    _exit(0);  // not reached
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Interrupt, AWriterInterruptedLeavesNoFileAndExitsNonZero) {
  const fs::path dir = testing::UniqueTempPath("interrupted_writer");
  fs::create_directories(dir);
  EXPECT_EQ(ExitCodeOfWriterInterruptedBy(SIGINT, dir / "out.csv"), 130);
  EXPECT_EQ(ExitCodeOfWriterInterruptedBy(SIGTERM, dir / "out.csv"), 143);
  EXPECT_TRUE(testing::ListFolder(dir).empty());
}

TEST(Interrupt, OutputsCommittedTogetherAllAppear) {
  const fs::path dir = testing::UniqueTempPath("committed_together");
  fs::create_directories(dir);
  {
    AtomicFileWriter a((dir / "a.csv").string()), b((dir / "b.json").string());
    a.stream() << "a";
    b.stream() << "b";
    EXPECT_TRUE(testing::ListFolder(dir).size() == 2);  // the two temporaries
    CommitTogether({&a, &b});
  }
  EXPECT_EQ(testing::ListFolder(dir),
            (std::vector<std::string>{"a.csv", "b.json"}));
  EXPECT_EQ(testing::FileContents(dir / "a.csv"), "a");
}

// Starts build/ident/<program> with stderr to a file.
pid_t Start(const std::string& program,
            const std::vector<std::string>& args,
            const std::string& err_path) {
  std::vector<std::string> words = {std::string(IDENT_BINARY_DIR) + "/ident/" +
                                    program};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions,
                                   STDERR_FILENO,
                                   err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(
      &actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// Waits until the child's stderr contains `text` (its progress), then sends
// SIGINT; returns the exit code, or -1 if the text never came.
int InterruptWhenItSays(pid_t pid,
                        const std::string& err_path,
                        const std::string& text) {
  bool seen = false;
  for (int k = 0; k < 1200 && !seen; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    seen = testing::FileContents(err_path).find(text) != std::string::npos;
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!seen) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Interrupt, ExciteInterruptedDuringTheDesignKeepsTheOldOutput) {
  const fs::path dir = testing::UniqueTempPath("interrupted_excite");
  fs::create_directories(dir);
  std::ofstream(dir / "traj.csv") << "an earlier trajectory\n";
  const std::string err = testing::UniqueTempPath("excite_sigint.txt");
  const pid_t pid = Start("excite",
                          {testing::DatasetPath("panda/model.yaml"),
                           "-o",
                           (dir / "traj.csv").string()},
                          err);
  EXPECT_EQ(InterruptWhenItSays(pid, err, "iteration 10,"), 130)
      << testing::FileContents(err);
  EXPECT_EQ(testing::ListFolder(dir), std::vector<std::string>{"traj.csv"});
  EXPECT_TRUE(testing::FileContents(dir / "traj.csv") ==
              "an earlier trajectory\n");
  EXPECT_NE(testing::FileContents(err).find(
                "excite: interrupted (SIGINT); unfinished "
                "output files removed\n"),
            std::string::npos);
}

TEST(Interrupt, IdentifyInterruptedWhileStreamingWritesNothing) {
  const fs::path dir = testing::UniqueTempPath("interrupted_identify");
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / "report.json") << "{\"earlier\": true}\n";
  // A long log (600k samples of a 3-joint arm), written compactly.
  const fs::path log = dir / "long.csv";
  {
    std::FILE* f = std::fopen(log.c_str(), "w");
    std::fprintf(f, "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,tau1,tau2,tau3\n");
    for (int k = 0; k < 600000; ++k) {
      const double t = 1e-3 * k;
      std::fprintf(f,
                   "%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,"
                   "%.4f,%.4f,%.4f\n",
                   t,
                   std::sin(t),
                   std::sin(1.3 * t),
                   std::sin(1.7 * t),
                   std::cos(t),
                   1.3 * std::cos(1.3 * t),
                   1.7 * std::cos(1.7 * t),
                   -std::sin(t),
                   -1.69 * std::sin(1.3 * t),
                   -2.89 * std::sin(1.7 * t),
                   std::cos(2 * t),
                   std::sin(3 * t),
                   std::cos(5 * t));
    }
    std::fclose(f);
  }
  const std::string err = testing::UniqueTempPath("identify_sigint.txt");
  const pid_t pid = Start("identify",
                          {log.string(),
                           "--model",
                           testing::DatasetPath("uarm2/model.yaml"),
                           "-o",
                           (dir / "out").string()},
                          err);
  EXPECT_EQ(InterruptWhenItSays(pid, err, " samples read"), 130)
      << testing::FileContents(err);
  EXPECT_EQ(testing::ListFolder(dir / "out"),
            std::vector<std::string>{"report.json"});
  EXPECT_TRUE(testing::FileContents(dir / "out" / "report.json") ==
              "{\"earlier\": true}\n");
  fs::remove(log);
}

}  // namespace
}  // namespace ident
