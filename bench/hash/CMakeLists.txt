find_package(OpenSSL REQUIRED)
mwarp_bench(hash_bench SOURCES sha256_bench.cc DEPS mwarp::hash OpenSSL::Crypto)
