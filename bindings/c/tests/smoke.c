/* A C user of chebrdf.h (tests/capi.rs builds and runs it): one transaction, a batch of
 * two, an error message. */
#include <stdio.h>
#include "chebrdf.h"

int main(void) {
    ChebrdfUnit *u = NULL;
    if (chebrdf_unit_new("{}", &u) != CHEBRDF_OK) {
        printf("error: %s\n", chebrdf_last_error());
        return 1;
    }
    const int64_t row[7] = {0, 0, 262144, 0, 26214, 260833, 8};
    uint32_t out = 0;
    if (chebrdf_eval(u, row, 7, &out, NULL) != CHEBRDF_OK) return 1;
    int64_t rows[14];
    for (int i = 0; i < 14; i++) rows[i] = row[i % 7];
    uint16_t batch[2] = {0, 0};
    if (chebrdf_eval_batch(u, rows, 2, batch) != CHEBRDF_OK) return 1;
    ChebrdfUnit *bad = NULL;
    int32_t status = chebrdf_unit_new("{\"w_out\": 0}", &bad);
    printf("latency %d ports %d out %u batch %u %u error %d: %s\n", chebrdf_latency(u),
           chebrdf_ports(u), out, batch[0], batch[1], status, chebrdf_last_error());
    chebrdf_unit_free(u);
    return bad == NULL ? 0 : 1;
}
