// The paths a test that runs one of the project's programs needs: the program's file and the
// folder it writes to. Each such test target gets its own generated definition
// (ltp_test_paths() in cmake/LtpTesting.cmake), for the reason ltp/source_tree.hpp gives: paths
// passed as -D defines made ccache miss the test's sources in every fresh clone.
#pragma once

namespace ltp::test_paths {

// The program under test (for example build/host/bin/ltp-sim).
const char* program();
// A folder of the build tree that the test may write to (created by the test when needed).
const char* out_dir();

}  // namespace ltp::test_paths
