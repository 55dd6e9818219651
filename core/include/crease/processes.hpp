#pragma once
// Work shared out to worker processes (benchmark suites, judge validation).
#include <functional>
#include <string>

namespace crease {

/// Runs work(0) ... work(jobs - 1), each in a forked child process (processes, not threads: the
/// physics engine keeps process-wide state), and waits for all. A child whose work throws prints
/// "`what`: job J: <message>" to stderr and exits 3. Returns how many children failed. jobs == 1
/// runs work(0) in this process (its exceptions propagate). Throws Error if fork fails.
int run_in_processes(int jobs, const std::function<void(int job)>& work, const std::string& what);

}  // namespace crease
