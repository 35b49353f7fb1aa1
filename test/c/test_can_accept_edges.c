/* Two acceptance rules at their edges: an ARM frame too far ahead of the
 * receiver's clock (implausible, not stale), and the nodes' session answer
 * heard by an end that is not the controller (accepted, but it opens no
 * session there: only the controller's end takes the session key from it),
 * and exact copies of both, which are refused as repeated. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "aes128_cmac.h"
#include "can/hyq_can_map.h"

/* ARM names the controller's tick: the nodes' own or the next is fresh, one
 * behind is a replay (stale), two or more ahead no genuine controller sends. */
static void test_an_arm_far_ahead_is_implausible_and_one_behind_stale(void **state)
{
    (void)state;
    hyq_can_endpoint_t ctrl, nodes;
    hyq_can_endpoint_init(&ctrl, HYQ_CAN_MASK_CTRL);
    hyq_can_endpoint_init(&nodes, HYQ_CAN_MASK_NODES);
    hyq_can_frame_t f;
    for (uint32_t k = 0; k <= 10; k++) { /* the nodes' clock at tick 10 */
        hyq_can_make_sync(&ctrl, k, &f);
        assert_int_equal(hyq_can_accept(&nodes, &f), HYQ_CAN_IDX_SYNC);
    }
    assert_int_equal(nodes.tick, 10);
    hyq_can_make_arm(&ctrl, HYQ_ARM_ARM, 12, 0, &f); /* two ahead: the CRC and counter hold */
    assert_int_equal(hyq_can_accept(&nodes, &f), HYQ_CAN_REJ_IMPLAUSIBLE);
    assert_int_equal(nodes.stats.implausible, 1);
    assert_true(nodes.implausible);
    hyq_can_make_arm(&ctrl, HYQ_ARM_ARM, 5000, 0, &f); /* far ahead, well inside the 24-bit range */
    assert_int_equal(hyq_can_accept(&nodes, &f), HYQ_CAN_REJ_IMPLAUSIBLE);
    assert_int_equal(nodes.stats.implausible, 2);
    assert_int_equal(nodes.stats.stale, 0);
    hyq_can_make_arm(&ctrl, HYQ_ARM_ARM, 9, 0, &f); /* one behind */
    assert_int_equal(hyq_can_accept(&nodes, &f), HYQ_CAN_REJ_STALE);
    assert_int_equal(nodes.stats.stale, 1);
    assert_int_equal(nodes.stats.implausible, 2);
    hyq_can_make_arm(&ctrl, HYQ_ARM_ARM, 11, 0, &f); /* the next tick: fresh */
    assert_int_equal(hyq_can_accept(&nodes, &f), HYQ_CAN_IDX_ARM);
    assert_int_equal(nodes.tick, 10); /* only SYNC moves the clock */
    /* the same frame again at the same tick: its counter and its tick repeat, a copy */
    assert_int_equal(hyq_can_accept(&nodes, &f), HYQ_CAN_REJ_REPEATED);
    assert_int_equal(nodes.stats.repeated, 1);
}

/* One key for every frame, the session key included (a test double of the
 * MAC: which key seals a frame is not what this test is about). */
static int one_key_cmac(void *ctx, unsigned key, const uint8_t *msg, size_t len, uint8_t tag[16])
{
    (void)key;
    aes128_cmac(ctx, msg, len, tag);
    return 0;
}

static int keep_bus_key(void *ctx, const uint8_t key[16])
{
    (void)ctx;
    (void)key;
    return 0;
}

static void test_the_session_answer_opens_a_session_at_the_controller_only(void **state)
{
    (void)state;
    static const uint8_t key[16] = { 0x2b, 0x7e, 0x15, 0x16, 0x28, 0xae, 0xd2, 0xa6,
                                     0xab, 0xf7, 0x15, 0x88, 0x09, 0xcf, 0x4f, 0x3c };
    static const uint8_t nc[HYQ_CAN_NONCE_BYTES] = { 1, 2, 3, 4, 5, 6 }, nn[HYQ_CAN_NONCE_BYTES] = { 9, 8, 7, 6, 5, 4 };
    aes128_cmac_key_t k;
    aes128_cmac_init(&k, key);
    const hyq_can_auth_t auth = { one_key_cmac, keep_bus_key, &k };
    /* the nodes' end that answers (LEG_LF sends SESSION_NODES), the load-cell
     * hub on an end of its own (a receiver of it), and the controller */
    hyq_can_endpoint_t nodes, foot, ctrl;
    hyq_can_endpoint_init(&nodes, HYQ_CAN_MASK_NODES);
    hyq_can_endpoint_init(&foot, 1u << HYQ_CAN_NODE_FOOT);
    hyq_can_endpoint_init(&ctrl, HYQ_CAN_MASK_CTRL);
    hyq_can_endpoint_set_auth(&nodes, &auth);
    hyq_can_endpoint_set_auth(&foot, &auth);
    hyq_can_endpoint_set_auth(&ctrl, &auth);
    hyq_can_frame_t f;
    assert_int_equal(hyq_can_answer_session(&nodes, nc, nn, &f), 0);
    assert_int_equal(hyq_can_frame_form(&f), HYQ_CAN_FORM_SECURED);
    assert_int_equal(hyq_can_accept(&foot, &f), HYQ_CAN_IDX_SESSION_NODES);
    assert_int_equal(foot.stats.accepted, 1);
    assert_false(foot.session);
    uint8_t got[HYQ_CAN_NONCE_BYTES];
    assert_int_equal(hyq_can_read_session(HYQ_CAN_IDX_SESSION_NODES, &f, got), 0);
    assert_memory_equal(got, nn, HYQ_CAN_NONCE_BYTES);
    assert_int_equal(hyq_can_accept(&ctrl, &f), HYQ_CAN_IDX_SESSION_NODES);
    assert_true(ctrl.session);
    /* the answer replayed once the session is open: no new key, refused as a copy */
    assert_int_equal(hyq_can_accept(&ctrl, &f), HYQ_CAN_REJ_REPEATED);
    assert_int_equal(ctrl.stats.repeated, 1);
    assert_true(ctrl.session);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_an_arm_far_ahead_is_implausible_and_one_behind_stale),
        cmocka_unit_test(test_the_session_answer_opens_a_session_at_the_controller_only),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
