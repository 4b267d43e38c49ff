// The commands of `manylight`, each in a file with the options it declares: render, watch and explain
// (render_commands.cpp); sweep, reference, bench, compare, merge, raybench and devices
// (eval_commands.cpp). Each takes main's argc/argv (the command at argv[1]) and returns the exit code.
#pragma once

namespace manylight {

int renderCommand(int argc, char** argv);
int watchCommand(int argc, char** argv);
int explainCommand(int argc, char** argv);
int sweepCommand(int argc, char** argv);
int referenceCommand(int argc, char** argv);
int benchCommand(int argc, char** argv);
int compareCommand(int argc, char** argv);
int mergeCommand(int argc, char** argv);
int rayBenchCommand(int argc, char** argv);
int devicesCommand(int argc, char** argv);

}  // namespace manylight
