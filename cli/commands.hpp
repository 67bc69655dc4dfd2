#pragma once
// One function per subcommand: each adds its flags to the app and runs when selected.
// Errors propagate as io::Error (mapped to sysexits in main.cpp) or CLI::Error (usage).

#include <CLI/CLI.hpp>

namespace declash::cli {

void add_generate_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_check_command(CLI::App& app);
void add_repair_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_report_command(CLI::App& app);
// import smpl / export smpl (cmd_smpl.cpp), registered under the import and export commands
void add_import_smpl_command(CLI::App& import);
void add_export_smpl_command(CLI::App& exp);
void add_pairs_command(CLI::App& app);
void add_merge_command(CLI::App& app);
// import robot / export robot (cmd_robot.cpp)
void add_import_robot_command(CLI::App& import);
void add_export_robot_command(CLI::App& exp);

}  // namespace declash::cli
