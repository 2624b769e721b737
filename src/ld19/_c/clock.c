/*
 * The host clock: a packet's arrival time on the device clock, and the windowed minimum of host - device time
 * (ld19._py.clock.HostClock is the twin).
 */
#include "assemble.h"

double
ld_last_arrival(const ld_assembler *a)
{
    int64_t span = a->p_end - a->p_start;
    if (span < 0) {
        span += LD_ANGLE_UNITS;
    }
    double sps = (double)a->cfg.limits.samples_per_second;
    double dt = a->p_speed > 0 ? (double)span / ((double)a->p_speed * 100.0) : 11.0 / sps;
    return (double)a->t_ms / 1000.0 + dt + a->cfg.tx_time;
}

double
ld_host_update(ld_assembler *a, double device_time, double host_time)
{
    double sample = host_time - device_time;
    while (a->host_len > 0) {
        int back = (a->host_head + a->host_len - 1) % LD_HOST_SAMPLES;
        if (a->host_val[back] < sample) {
            break;
        }
        a->host_len--;
    }
    if (a->host_len == LD_HOST_SAMPLES) { /* full: the oldest sample goes */
        a->host_head = (a->host_head + 1) % LD_HOST_SAMPLES;
        a->host_len--;
    }
    int slot = (a->host_head + a->host_len) % LD_HOST_SAMPLES;
    a->host_dev[slot] = device_time;
    a->host_val[slot] = sample;
    a->host_len++;
    double horizon = device_time - a->cfg.host_window;
    while (a->host_dev[a->host_head] < horizon) {
        a->host_head = (a->host_head + 1) % LD_HOST_SAMPLES;
        a->host_len--;
    }
    return a->host_val[a->host_head];
}
