/*
 * utf8.h - strict UTF-8 (no overlong forms, no surrogates, nothing past U+10FFFF), for text
 * that reaches JSON and XML output. Header-only; no state, no errors beyond the return values.
 */
#ifndef HP_UTF8_H
#define HP_UTF8_H

#include <stddef.h>

/* Length of the valid UTF-8 sequence at s (1..4), or 0 if there is none. Reads at most as far
 * as a NUL byte, which is never a continuation byte. */
static inline size_t hp_utf8_len(const unsigned char *s) {
    unsigned char c = s[0];
    if (c < 0x80) return 1;
    if (c >= 0xc2 && c <= 0xdf) return (s[1] & 0xc0) == 0x80 ? 2 : 0;
    if (c >= 0xe0 && c <= 0xef) {
        unsigned char lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
        if (s[1] < lo || s[1] > hi) return 0;
        return (s[2] & 0xc0) == 0x80 ? 3 : 0;
    }
    if (c >= 0xf0 && c <= 0xf4) {
        unsigned char lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
        if (s[1] < lo || s[1] > hi) return 0;
        if ((s[2] & 0xc0) != 0x80 || (s[3] & 0xc0) != 0x80) return 0;
        return 4;
    }
    return 0;
}

/* Offset of the first byte of the NUL-terminated s[0..n) that starts no valid sequence, or n. */
static inline size_t hp_utf8_invalid_at(const char *s, size_t n) {
    const unsigned char *p = (const unsigned char *)s;
    for (size_t i = 0; i < n;) {
        size_t k = hp_utf8_len(p + i);
        if (!k || k > n - i) return i;
        i += k;
    }
    return n;
}

#endif
