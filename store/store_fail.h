/* store_fail.h - the store's one way to report an error: a message into the caller's buffer
 * (err may be NULL) and the code returned. Internal to store/. */
#ifndef STORE_FAIL_H
#define STORE_FAIL_H

#include <stdarg.h>
#include <stdio.h>

__attribute__((format(printf, 4, 5))) static inline int store_fail(char *err, size_t errlen,
                                                                   int code, const char *fmt, ...) {
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

#endif
