// BlobExtractor is a template over the score callback; this unit checks the header compiles alone.
#include "sextant/ball_detector/blob_extractor.hpp"
