#pragma once
// Whether this test binary runs under AddressSanitizer, which reserves terabytes of address space
// and so cannot run under an address-space limit (tests that set RLIMIT_AS skip there).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif
