/*
 * checkpoint.h - the byte format of the checkpoints (docs/checkpoints.md): a
 * section is
 *
 *   header   magic "HYQCKPT\0", format version, kind (simulator, controller),
 *            the build's identity, the identity digest of what the state
 *            belongs to (the robot model and world options; the controller's
 *            configuration), the payload's length
 *   payload  the state, field by field, little-endian, IEEE-754 bits
 *   trailer  SHA-256 of header and payload
 *
 * Every integer of the header and the payload is little-endian whatever the
 * machine; the lengths are the build's constants.  A state is written, read,
 * measured and hashed by ONE visit function over a ckpt_io_t, so that the
 * four cannot disagree about the fields or their order.  The visit
 * functions: sim_checkpoint.cpp, ctrl_checkpoint.c.
 */
#ifndef HYQ_CHECKPOINT_H
#define HYQ_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CKPT_FORMAT_VERSION 1u
#define CKPT_MAGIC_LEN      8        /* "HYQCKPT" and its NUL */
#define CKPT_BUILD_ID_LEN   80       /* ASCII, NUL-padded */
#define CKPT_DIGEST_LEN     32       /* SHA-256 */
#define CKPT_HEADER_LEN     (CKPT_MAGIC_LEN + 4 + 4 + CKPT_BUILD_ID_LEN + CKPT_DIGEST_LEN + 8)
#define CKPT_TRAILER_LEN    CKPT_DIGEST_LEN
/* Where the header's fields are (the tests alter them). */
#define CKPT_OFF_VERSION    CKPT_MAGIC_LEN
#define CKPT_OFF_KIND       (CKPT_OFF_VERSION + 4)
#define CKPT_OFF_BUILD_ID   (CKPT_OFF_KIND + 4)
#define CKPT_OFF_IDENTITY   (CKPT_OFF_BUILD_ID + CKPT_BUILD_ID_LEN)
#define CKPT_OFF_LENGTH     (CKPT_OFF_IDENTITY + CKPT_DIGEST_LEN)

/* Section kinds: four ASCII letters read as a little-endian word. */
#define CKPT_KIND_SIM  0x4d495348u   /* "HSIM" */
#define CKPT_KIND_CTRL 0x4c525443u   /* "CTRL" */
#define CKPT_KIND_HAL  0x424c4148u   /* "HALB": a HAL backend's own state (hal/) */
#define CKPT_KIND_TRIAL 0x41495254u  /* "TRIA": a program's trial (tools/hyq_ctrl/trial_checkpoint.c) */

/* Why a checkpoint was refused (returned negated). */
typedef enum {
    CKPT_OK = 0,
    CKPT_E_SPACE,      /* save: the buffer is too small */
    CKPT_E_TRUNCATED,  /* shorter than its header says */
    CKPT_E_FOREIGN,    /* not a checkpoint (magic), or longer than one section */
    CKPT_E_VERSION,    /* another format version */
    CKPT_E_KIND,       /* a section of another kind */
    CKPT_E_CORRUPT,    /* the SHA-256 trailer does not match, or the payload's fields do not */
    CKPT_E_BUILD,      /* written by another build */
    CKPT_E_IDENTITY,   /* of another model, world options or configuration */
    CKPT_E_STATE       /* a state this build cannot carry (or run: another kernel) */
} ckpt_error_t;

/* The identity of this build: the commit (and whether the tree was dirty),
 * a digest of the compilers' flags, the compiler's version. */
const char *ckpt_build_id(void);

/* ---- the field stream */
typedef enum { CKPT_IO_SIZE, CKPT_IO_WRITE, CKPT_IO_READ, CKPT_IO_HASH } ckpt_io_mode_t;

typedef struct {
    ckpt_io_mode_t mode;
    uint8_t *buf;          /* WRITE, READ: the payload */
    size_t len, pos;       /* its length; the bytes done so far (SIZE: counted) */
    int overrun;           /* a field would have passed len */
    void *hash;            /* HASH: the digest being fed (ckpt_io_hash_begin) */
} ckpt_io_t;

void ckpt_io_size(ckpt_io_t *io);
void ckpt_io_write(ckpt_io_t *io, uint8_t *buf, size_t len);
void ckpt_io_read(ckpt_io_t *io, const uint8_t *buf, size_t len);
/* 0, or -1 if the digest cannot be set up; ckpt_io_hash_end writes it and frees it. */
int  ckpt_io_hash_begin(ckpt_io_t *io);
void ckpt_io_hash_end(ckpt_io_t *io, uint8_t digest[CKPT_DIGEST_LEN]);

/* n values of each width.  READ stores what the payload holds; the others only read *v. */
void ckpt_io_u8(ckpt_io_t *io, uint8_t *v, size_t n);
void ckpt_io_u32(ckpt_io_t *io, uint32_t *v, size_t n);
void ckpt_io_i32(ckpt_io_t *io, int32_t *v, size_t n);
void ckpt_io_u64(ckpt_io_t *io, uint64_t *v, size_t n);
void ckpt_io_f32(ckpt_io_t *io, float *v, size_t n);
void ckpt_io_f64(ckpt_io_t *io, double *v, size_t n);
/* The C types whose width the ABI fixes: int as 32 bits, unsigned long as 64. */
void ckpt_io_int(ckpt_io_t *io, int *v, size_t n);
void ckpt_io_ulong(ckpt_io_t *io, unsigned long *v, size_t n);
/* Bytes with their length in front: HASH only (names in an identity). */
void ckpt_io_text(ckpt_io_t *io, const char *s, size_t n);

/* ---- sections */
static inline size_t ckpt_section_size(size_t payload_len) { return CKPT_HEADER_LEN + payload_len + CKPT_TRAILER_LEN; }
/* Writes the header and the trailer around the payload already at
 * buf + CKPT_HEADER_LEN (payload_len bytes); buf holds ckpt_section_size(payload_len). */
void ckpt_seal(uint8_t *buf, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN], size_t payload_len);
/* Checks a section of `kind` against this build and `identity` (in that
 * order: length, magic, version, kind, length again, SHA-256, build,
 * identity).  0 with the payload in *payload, *payload_len; or -CKPT_E_*
 * with one line in err. */
int  ckpt_open(const uint8_t *buf, size_t len, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN],
               const uint8_t **payload, size_t *payload_len, char *err, size_t errlen);
/* The one line of a refusal into err (when errlen > 0); returns -code. */
int  ckpt_refuse(char *err, size_t errlen, ckpt_error_t code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* The whole length of the section at buf as its header gives it (a file of
 * several sections is split with it), or 0 when len cannot hold a header or
 * buf does not start with the magic. */
size_t ckpt_section_len_at(const uint8_t *buf, size_t len);
/* The small sections (a backend's, a program's): one visit function lists the
 * fields of `state`.  Save: the sealed section into buf (len bytes of room;
 * buf NULL: nothing written); its size, or 0 when len is too small.
 * Restore: ckpt_open, then the fields into state; 0, or -CKPT_E_* with one
 * line in err and state untouched. */
typedef void (*ckpt_visit_t)(ckpt_io_t *io, void *state);
size_t ckpt_save_visit(void *buf, size_t len, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN],
                       ckpt_visit_t visit, void *state);
int ckpt_restore_visit(const void *buf, size_t len, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN],
                       ckpt_visit_t visit, void *state, char *err, size_t errlen);
/* SHA-256 of n bytes (the tests reseal altered sections with it). */
void ckpt_sha256(const void *data, size_t n, uint8_t digest[CKPT_DIGEST_LEN]);

#ifdef __cplusplus
}
#endif
#endif
