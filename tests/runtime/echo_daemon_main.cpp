// runtime_echo_daemon: the test daemon as a process (multi-process tests of tests/runtime).
#include "echo_daemon.hpp"

int main(int argc, char** argv) { return sextant::runtime::testing::echo_daemon_main(argc, argv); }
