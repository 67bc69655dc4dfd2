// declash: bulk-clean motion datasets of self-collisions. Thin CLI11 wiring of io/ and engine/.

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <exception>

#include "cli/commands.hpp"
#include "cli/crash_guard.hpp"
#include "cli/common_options.hpp"
#include "cli/exit_codes.hpp"
#include "cli/interrupt.hpp"
#include "cli/unknown_command.hpp"
#include "io/error.hpp"

int main(int argc, char** argv) {
  using namespace declash::cli;
  // a write past `ulimit -f` must fail with EFBIG (a clear error), not kill the process
  std::signal(SIGXFSZ, SIG_IGN);
  install_crash_guard();
  install_interrupt_handlers();
  auto logger = spdlog::stderr_color_mt("declash");
  logger->set_pattern("declash: %^%l%$: %v");
  spdlog::set_default_logger(logger);

  CLI::App app{"declash: find and remove self-collisions in motion datasets, reproducibly.\n"};
  app.footer(kExitCodeHelp);
  app.require_subcommand(1);
  app.set_version_flag("--version", DECLASH_VERSION " (" DECLASH_GIT_COMMIT ")");
  add_generate_command(app);
  add_import_command(app);
  add_export_command(app);
  add_info_command(app);
  add_check_command(app);
  add_repair_command(app);
  add_compare_command(app);
  add_report_command(app);
  add_pairs_command(app);
  add_merge_command(app);
  add_exit_codes_to_help(app);

  if (const auto message = unknown_command_message(app, argc, argv)) {
    spdlog::error("{} (see --help)", *message);
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
    return kExitOk;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit status (check --exit-code), not an error
  } catch (const CLI::ParseError& e) {
    spdlog::error("{} (see --help)", e.what());
    return kExitUsage;
  } catch (const declash::io::Error& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(e.kind());
  } catch (const std::bad_alloc&) {
    spdlog::error("out of memory");
    return kExitSoftware;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return kExitSoftware;
  }
}
