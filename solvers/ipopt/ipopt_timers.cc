// Ipopt's task timers on the monotonic clock instead of getrusage.
//
// Ipopt 3.11 times every task of every iteration (TimedTask::Start / End, inline in
// IpTimedTask.hpp) through Ipopt::CpuTime() and Ipopt::SysTime(), each one getrusage system
// call, always on: about 2600 calls in a 10-evaluation solve of a 14-variable control problem,
// and on this machine kind (a paravirtualised VM, where a system call costs ~2 us) 60% of the
// solve's time once the linear solver is the dense one (perf, issue 13). No option switches
// them off in 3.11. libipopt calls both through its PLT, so these definitions, which the
// dynamic linker finds first (libassistopt_solvers is loaded before the libipopt it needs),
// take their place for every caller in the process; their only callers are Ipopt's timers.
//
// What changes: Ipopt's "CPU time" is the monotonic wall clock since the first call (vDSO,
// no system call) and its "system time" is 0. Ipopt uses the CPU time for two things: the
// timing statistics (print_timing_statistics; wall time then, labelled CPU) and the
// max_cpu_time limit, which becomes a wall-time limit: what the adapter's Budget::max_seconds
// means anyway (the guard enforces wall time too). The iterates do not depend on either.
// With a static libipopt.a the link would find two definitions and fail: the build uses the
// shared library (pkg-config ipopt).
#include <chrono>
#include <coin/IpUtils.hpp>

namespace Ipopt {

Number CpuTime() {
  static const auto start = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Number SysTime() { return 0.0; }

}  // namespace Ipopt
