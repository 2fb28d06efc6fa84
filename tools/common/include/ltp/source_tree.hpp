// Where this build's source tree is, for the programs and tests that read the project's own
// files (ltp-sim's configs and plot script, the tests' robots and plant configs).
//
// Why functions and not a -D define: a define carries the clone's absolute path into the command
// line of every file that includes it, so ccache missed each of those files in every fresh
// clone (31 misses, most of a fresh clone's host build, 20 Dec). The path is compiled into one
// generated file instead (tools/common/src/source_tree.cpp.in), and only that file is rebuilt.
#pragma once

namespace ltp::source_tree {

// The source tree's root folder (the one with the top-level CMakeLists.txt), no trailing slash.
const char* root();
// root() + "/models": the bundled robots.
const char* models_dir();

}  // namespace ltp::source_tree
