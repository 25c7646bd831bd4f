// batch on a real single-node Slurm cluster (slurmctld, slurmd and munge
// started by the test): a cancelled task resumes and the merge equals one
// extract.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "batch_exec.h"
#include "cli_exec.h"
#include "wristcompass/internal/model_files.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace wc::test;
using nlohmann::json;

// ---- a real Slurm cluster of one node, on 127.0.0.1 -------------------------

bool OnPath(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

int FreePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

// munged, slurmctld and slurmd in the foreground, stopped by pid on exit.
class LocalSlurm {
 public:
  explicit LocalSlurm(std::string dir) : dir_(std::move(dir)) {}
  ~LocalSlurm() {
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) kill(*it, SIGTERM);
    for (pid_t pid : pids_) {
      for (int i = 0; i < 50 && waitpid(pid, nullptr, WNOHANG) == 0; ++i) usleep(100000);
      if (kill(pid, 0) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
  }

  bool Start(std::string* error) {
    for (const char* sub : {"state", "spool", "log"}) fs::create_directories(dir_ + "/" + sub);
    fs::permissions(dir_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
    {
      std::ofstream key(dir_ + "/munge.key", std::ios::binary);
      std::ifstream random("/dev/urandom", std::ios::binary);
      std::vector<char> bytes(1024);
      random.read(bytes.data(), bytes.size());
      key.write(bytes.data(), bytes.size());
    }
    fs::permissions(dir_ + "/munge.key", fs::perms::owner_read);
    WriteConfig();
    setenv("SLURM_CONF", (dir_ + "/slurm.conf").c_str(), 1);
    const std::string log = dir_ + "/log/";
    if (!Spawn({"munged", "-F", "--force", "--socket=" + dir_ + "/munge.sock",
                "--key-file=" + dir_ + "/munge.key", "--pid-file=" + dir_ + "/munged.pid",
                "--log-file=" + log + "munged.log", "--seed-file=" + dir_ + "/munge.seed"},
               log + "munged.out") ||
        !WaitFor([&] { return fs::exists(dir_ + "/munge.sock"); }, 10) ||
        !Spawn({"slurmctld", "-D", "-f", dir_ + "/slurm.conf"}, log + "slurmctld.out") ||
        !Spawn({"slurmd", "-D", "-f", dir_ + "/slurm.conf", "-N", "wcnode"}, log + "slurmd.out") ||
        !WaitFor([] { return Exec0("sinfo -h -o %T").find("idle") != std::string::npos; }, 30)) {
      *error = "the cluster did not come up; see " + dir_ +
               "/log: " + Slurp(log + "slurmctld.out") + Slurp(log + "slurmd.out");
      return false;
    }
    return true;
  }

  // Runs a shell command, returns its stdout.
  static std::string Exec0(const std::string& cmd) {
    FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r");
    std::string out;
    char buf[512];
    for (size_t n; p && (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    if (p) pclose(p);
    return out;
  }

  static bool WaitFor(const std::function<bool()>& ready, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!ready()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return true;
  }

 private:
  void WriteConfig() {
    const std::string d = dir_;
    std::ofstream c(d + "/slurm.conf");
    c << "ClusterName=wctest\nSlurmctldHost=localhost(127.0.0.1)\n"
      << "SlurmctldPort=" << FreePort() << "\nSlurmdPort=" << FreePort() << "\n"
      << "SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\nCredType=cred/munge\n"
      << "AuthInfo=socket=" << d << "/munge.sock\n"
      << "StateSaveLocation=" << d << "/state\nSlurmdSpoolDir=" << d << "/spool\n"
      << "SlurmctldPidFile=" << d << "/slurmctld.pid\nSlurmdPidFile=" << d << "/slurmd.pid\n"
      << "SlurmctldLogFile=" << d << "/log/slurmctld.log\n"
      << "SlurmdLogFile=" << d << "/log/slurmd.log\n"
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
      << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
      << "MpiDefault=none\nSwitchType=switch/none\nReturnToService=2\n"
      << "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core_Memory\n"
      << "SchedulerType=sched/backfill\n"
      << "NodeName=wcnode NodeHostname=localhost NodeAddr=127.0.0.1 CPUs="
      << std::max(1u, std::thread::hardware_concurrency()) << " RealMemory=4000 State=UNKNOWN\n"
      << "PartitionName=wc Nodes=wcnode Default=YES MaxTime=INFINITE State=UP\n";
  }

  bool Spawn(const std::vector<std::string>& argv, const std::string& out) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return false;
    pids_.push_back(pid);
    return true;
  }

  std::string dir_;
  std::vector<pid_t> pids_;
};

// Five real Aria clips as a job array of 3 tasks; the task of shard 1 is
// cancelled (scancel) once its first clip is done; a resubmission computes
// only the clip that was lost; the merge equals one local extract byte for byte.
TEST(BatchSlurm, ACancelledTaskResumesAndTheMergeEqualsOneExtract) {
  for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "scancel", "squeue"})
    if (!OnPath(tool)) GTEST_SKIP() << tool << " missing: run scripts/setup (slurm-wlm, munge)";
  if (geteuid() != 0) GTEST_SKIP() << "slurmd runs jobs as root here: run as root";
  const std::string clips = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/clip-0018";
  std::string inputs;
  for (const char* id : {"52", "56", "59", "67", "68"}) {
    if (!fs::exists(clips + id + ".mp4")) GTEST_SKIP() << clips << id << ".mp4 missing";
    inputs += " " + clips + id + ".mp4";
  }
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "models missing: run scripts/fetch_models";
  const std::string d = Dir() + "/batch_slurm";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string plan = d + "/plan";
  const CliRun p = Exec("batch plan" + inputs + " -o " + plan + " --shards 3 -- --fov 100");
  ASSERT_EQ(p.code, 0) << p.err;
  // 150 frames each, largest first onto the lightest: shards {0,3} {1,4} {2}.
  std::string error;
  LocalSlurm slurm(d + "/slurm");
  ASSERT_TRUE(slurm.Start(&error)) << error;

  const std::string job = LocalSlurm::Exec0("sbatch --parsable " + plan + "/sbatch.sh");
  ASSERT_FALSE(job.empty()) << "sbatch failed";
  const std::string job_id = job.substr(0, job.find_first_of(";\n"));
  ASSERT_TRUE(
      LocalSlurm::WaitFor([&] { return Record(plan, 1).value("state", "") == "done"; }, 300))
      << Slurp(plan + "/logs/task-1.err");
  ASSERT_EQ(std::system(("scancel " + job_id + "_1").c_str()), 0);
  auto idle = [&] { return LocalSlurm::Exec0("squeue -h -j " + job_id).empty(); };
  ASSERT_TRUE(LocalSlurm::WaitFor(idle, 300)) << "the job array did not end";
  ASSERT_NE(Record(plan, 4).value("state", ""), "done")
      << "the cancel came after shard 1 had finished: nothing to resume";
  EXPECT_NE(Slurp(plan + "/logs/task-1.err").find("CANCELLED"), std::string::npos);
  std::map<int, std::string> first;
  for (int i = 0; i < 5; ++i) first[i] = Record(plan, i).value("job", "");
  EXPECT_EQ(StateCounts(Status(plan))["done"], 4) << "every clip but the cancelled one";

  const std::string again = LocalSlurm::Exec0("sbatch --parsable " + plan + "/sbatch.sh");
  const std::string again_id = again.substr(0, again.find_first_of(";\n"));
  ASSERT_FALSE(again_id.empty());
  auto again_idle = [&] { return LocalSlurm::Exec0("squeue -h -j " + again_id).empty(); };
  ASSERT_TRUE(LocalSlurm::WaitFor(again_idle, 300)) << "the resubmission did not end";
  std::set<int> recomputed;
  for (int i = 0; i < 5; ++i)
    if (Record(plan, i).value("job", "") != first[i]) recomputed.insert(i);
  EXPECT_EQ(recomputed, std::set<int>{4}) << "only the clip lost with the cancelled task";
  EXPECT_NE(Slurp(plan + "/logs/task-1.err").find("1 done before, 1 computed"), std::string::npos)
      << Slurp(plan + "/logs/task-1.err");
  EXPECT_EQ(StateCounts(Status(plan))["done"], 5);

  ASSERT_EQ(Exec("batch merge " + plan + " -o " + d + "/merged.csv").code, 0);
  const CliRun one = Exec("extract" + inputs + " -o " + d + "/one.csv --fov 100 --threads 1 -q");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(Slurp(d + "/merged.csv"), Slurp(d + "/one.csv"));
}

}  // namespace
