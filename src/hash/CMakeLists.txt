# SHA-256 from OpenSSL's libcrypto: Debian libssl-dev, installed by scripts/setup.sh.
find_package(OpenSSL REQUIRED)
mwarp_module(hash SOURCES sha256.cc DEPS OpenSSL::Crypto)
