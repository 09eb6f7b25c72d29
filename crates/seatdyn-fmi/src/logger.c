/* The fmi2CallbackLogger an imported FMU calls: formats the printf-style message
 * and hands the text to seatdyn_fmi_log_sink (Rust). */
#include <stdarg.h>
#include <stdio.h>

void seatdyn_fmi_log_sink(void *env, const char *instance, int status, const char *category,
                          const char *text);

void seatdyn_fmi_logger(void *env, const char *instance, int status, const char *category,
                        const char *message, ...) {
    char text[4096];
    va_list args;
    va_start(args, message);
    if (message) {
        vsnprintf(text, sizeof text, message, args);
    } else {
        text[0] = '\0';
    }
    va_end(args);
    seatdyn_fmi_log_sink(env, instance, status, category, text);
}
