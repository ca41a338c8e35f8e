/* A stand-in for Windows' bcryptprimitives.dll under wine 8.0 (Debian 12's), which lacks it.
 * Rust's standard library (1.78 on; Windows 10 is its minimum) imports ProcessPrng from that
 * system DLL for its random seeds, so the FMU's Windows binary does not load under such a wine
 * without it. ProcessPrng fills the buffer with random bytes and always succeeds (its documented
 * contract); here BCryptGenRandom, which wine implements, provides them. tests/platforms builds
 * this with mingw and puts it on WINEPATH; it is never shipped: Windows has its own. */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG) != 0)
            return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
