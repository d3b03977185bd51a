// The `landscape` command line: one program, one subcommand per job (commands.h).
#include <malloc.h>
#include <pcl/console/print.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "commands.h"
#include "landscape/core/error.h"

int main(int argc, char** argv) {
  // PCL's readers print their own messages; the CLI prints one sentence per problem instead.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  // The classifier's per-frame buffers (tracks, graph: megabytes each) are freed and taken again
  // every frame; glibc would hand them back to the kernel each time and fault them in again
  // (street, 60 frames: 8 % of the run's CPU time). Kept in the heap below these sizes instead.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);

  CLI::App app{"landscape: SLAM among moving people and cars (landscape theory of aggregation)"};
  app.require_subcommand(1);
  landscape::cli::addInfoCommand(app);
  landscape::cli::addConvertCommand(app);
  landscape::cli::addClassifyCommand(app);
  landscape::cli::addRegisterCommand(app);
  landscape::cli::addSlamCommand(app);
  landscape::cli::addMapCommand(app);
  landscape::cli::addSimulateCommand(app);
  landscape::cli::addEvalCommand(app);
  landscape::cli::installInterruptHandlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const landscape::cli::Interrupted& e) {
    std::cerr << "\nlandscape: " << e.what() << "\n";
    return 128 + e.signal;
  } catch (const landscape::InputError& e) {
    std::cerr << "landscape: " << e.what() << "\n";
    return 2;
  } catch (const landscape::OutputError& e) {
    std::cerr << "landscape: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "landscape: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "landscape: internal error: " << e.what() << "\n";
    return 1;
  }
  // what went to standard output must have arrived (`info x > /dev/full` exited 0, issue #21)
  std::cout.flush();
  errno = 0;
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "landscape: cannot write to standard output"
              << (errno ? std::string(": ") + std::strerror(errno) : std::string(" (disk full or closed?)"))
              << "\n";
    return 2;
  }
  return 0;
}
