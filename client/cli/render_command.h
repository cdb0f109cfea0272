// `dpnav render`: a picture (SVG, optionally PNG) of a map file, its skeleton
// graph, the skeleton path and the planners' paths for one query, the DP
// iterations and the thinning image part-way (paper Figs. 3 to 7).
// Runs on the calling thread; writes the files it is told to and one JSON
// line on stdout.
#ifndef DPNAV_CLIENT_CLI_RENDER_COMMAND_H_
#define DPNAV_CLIENT_CLI_RENDER_COMMAND_H_

namespace dpnav::cli {

// dpnav render --map FILE [--scen FILE [--id K] | --from X,Y --to X,Y]
//   [--planner P[,P...]] [--robot-radius R] --out FILE.svg [--png FILE.png]
//   [--no-skeleton] [--iterations] [--thinning N|final] ...  (see --help)
int RunRender(int argc, char** argv);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_RENDER_COMMAND_H_
