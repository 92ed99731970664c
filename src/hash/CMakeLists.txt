mwarp_module(hash SOURCES sha256.cc)
