// sextant-logplayer: replay a CARMEN log, an LCM log or an image folder on LCM (see --help).
#include "sextant/logplayer/player_command.hpp"

int main(int argc, char** argv) { return sextant::logplayer::player_command(argc, argv, false); }
