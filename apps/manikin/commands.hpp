// Subcommands that live in their own file: each adds itself to the CLI and says how to run
// once parsed. main.cpp holds the older ones and calls these.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

struct Command {
  CLI::App* app = nullptr;           // the subcommand; run() when it was given
  std::function<int()> run;          // exit status; InputError propagates (exit 2)
};

Command add_retarget_command(CLI::App& app);  // cmd_retarget.cpp: manikin retarget, manikin mapping
Command add_mapping_command(CLI::App& app);
Command add_stream_command(CLI::App& app);    // cmd_stream.cpp: manikin stream
Command add_study_command(CLI::App& app);     // cmd_study.cpp: manikin study

// The program's own command line, as main received it (for a subcommand that hands the run to
// another program: `study --optimise`).
void set_command_line(int argc, char** argv);
const std::vector<std::string>& command_line();
