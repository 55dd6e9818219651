#include <crease/error.hpp>
#include <crease/processes.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace crease {

int run_in_processes(int jobs, const std::function<void(int)>& work, const std::string& what) {
  if (jobs < 1) throw Error(what + ": need at least one job");
  if (jobs == 1) {
    work(0);
    return 0;
  }
  std::fflush(nullptr);  // children must not flush the parent's buffered output again
  std::vector<pid_t> children;
  for (int j = 0; j < jobs; ++j) {
    const pid_t pid = ::fork();
    if (pid < 0) throw Error(what + ": fork failed: " + std::strerror(errno));
    if (pid == 0) {
      int code = 0;
      try {
        work(j);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\n%s: job %d: %s\n", what.c_str(), j, e.what());
        code = 3;
      }
      std::fflush(nullptr);
      std::_Exit(code);
    }
    children.push_back(pid);
  }
  int failed = 0;
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    failed += !WIFEXITED(status) || WEXITSTATUS(status) != 0;
  }
  return failed;
}

}  // namespace crease
