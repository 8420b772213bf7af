#pragma once
// The main() of every qrl tool: the shared signal handler (temporaries, plot folder, children),
// then run(argc, argv), with the exit codes of SPEC §5: 2 invalid input, 3 unstable or floppy,
// 4 a solver did not converge or missed its promised accuracy, 1 out of memory or any other
// failure; each message prefixed with the tool's name.
namespace qrl::internal {

int tool_main(const char* name, int (*run)(int, char**), int argc, char** argv);

}  // namespace qrl::internal
