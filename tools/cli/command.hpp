#pragma once
// The `fuzzyrl` command line: each subcommand lives in its own cmd_*.cpp file and
// registers itself here, so areas add commands without touching a shared list.
//
// Conventions for every subcommand:
//  - figures go to stdout; with --json exactly one JSON object and nothing else;
//  - progress and diagnostics go to stderr;
//  - bad input throws UserError (exit 2, "fuzzyrl <cmd> <sub>: error: ..."), as does
//    every parse error of CLI11; a failed check (e.g. a replay mismatch) returns exit
//    code 1 via set_exit_code(); any other exception is a failed run (exit 3). With
//    --json an error is also printed as {"error", "exit_code", "command"} on stdout
//    (main.cpp; the codes are listed in `fuzzyrl --help`).
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fuzzyrl::cli {

// An error in what the user gave us: a file, an option, a value.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Adds one subcommand (with its options and callback) to the top-level app.
// Options are bound to state held by shared_ptr captured in the callback (CLI11
// 2.1: add_flag("--json", *flag, "help") with a bool, not the 2-string overload).
using CommandSetup = std::function<void(CLI::App& app)>;

// Registers a setup function; used through a static Registrar in each cmd_*.cpp.
struct Registrar {
  Registrar(const char* name, CommandSetup setup);
};

// The `bench` group the benchmark commands share (created by the first to ask).
CLI::App* bench_group(CLI::App& app);

// Runs one subcommand in this process as the command line would (`args` without the
// program name, e.g. {"fpsrl", "--plant", "cartpole", ...}): a fresh app with every
// registered command, the same option checks. For commands that drive others
// (`fuzzyrl paper`) and stay inside one MPI job. Throws UserError for a parse error or
// bad input (the message names the command), the command's other exceptions as they
// are; returns the exit code the command set (and resets it to 0).
int run_command(const std::vector<std::string>& args);

// The process exit code a command wants (0 by default).
void set_exit_code(int code);
int exit_code();

}  // namespace fuzzyrl::cli
