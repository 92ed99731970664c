mwarp_module(warp SOURCES mlbspline.cc windows.cc DEPS mwarp_core)
