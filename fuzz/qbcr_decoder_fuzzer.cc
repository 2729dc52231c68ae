// libFuzzer target: the SC3DMC decoder on QBCR streams (mirrors `p25dec -i x.s3d` on a QBCR
// stream): sva_decoder_fuzzer.cc with the encoding mode byte fixed to 0. Seeds:
// fuzz/qbcr_decoder_seeds/ (small p25 QBCR streams, every binarization).
#define P25_FUZZ_ENCODING_MODE 0
#include "fuzz/sva_decoder_fuzzer.cc"
