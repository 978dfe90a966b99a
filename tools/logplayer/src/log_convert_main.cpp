// sextant-log-convert IN OUT.lcmlog: write a standard LCM event log (see --help).
#include "sextant/logplayer/player_command.hpp"

int main(int argc, char** argv) { return sextant::logplayer::player_command(argc, argv, true); }
