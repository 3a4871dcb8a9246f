#include "delegation/protocol.h"

#include "common/error.h"

namespace tstsim::delegation::wire {
namespace {

struct Writer {
  std::vector<std::uint8_t> out;
  void u(std::uint64_t v) {
    while (v >= 0x80) {
      out.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    out.push_back(static_cast<std::uint8_t>(v));
  }
  void s(std::int64_t v) {
    u((static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63));
  }
};

// Reads what Writer wrote. Bytes that are not such a message (truncated, a varint longer than
// 64 bits, a count larger than what follows, a value out of its field's range) throw an
// InputError naming the byte offset: decoding never reads past the end and never aborts.
struct Reader {
  const std::vector<std::uint8_t>& in;
  std::size_t pos = 0;
  [[noreturn]] void bad(const std::string& what) const {
    throw InputError("protocol message, byte " + std::to_string(pos), what);
  }
  std::uint64_t u() {
    std::uint64_t v = 0;
    for (int shift = 0;; shift += 7) {
      if (pos >= in.size()) bad("truncated: the message ends inside a number");
      const std::uint8_t b = in[pos++];
      if (shift == 63 && (b & 0x7e) != 0) bad("a number longer than 64 bits");
      v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if ((b & 0x80) == 0) return v;
      if (shift == 63) bad("a number longer than 64 bits");
    }
  }
  std::int64_t s() {
    const std::uint64_t z = u();
    return static_cast<std::int64_t>((z >> 1) ^ (~(z & 1) + 1));
  }
  std::uint64_t at_most(std::uint64_t limit, const char* what) {
    const std::uint64_t v = u();
    if (v > limit)
      bad(std::string(what) + " " + std::to_string(v) + " out of range (at most " +
          std::to_string(limit) + ")");
    return v;
  }
  std::int32_t s32(const char* what) {
    const std::int64_t v = s();
    if (v < INT32_MIN || v > INT32_MAX) bad(std::string(what) + " out of the 32-bit range");
    return static_cast<std::int32_t>(v);
  }
  // An int16 as the encoder writes it (a negative one sign-extended to 64 bits).
  std::int16_t s16(const char* what) {
    const std::uint64_t v = u();
    if (v <= 0x7fff) return static_cast<std::int16_t>(v);
    if (v >= ~std::uint64_t{0x7fff}) return static_cast<std::int16_t>(static_cast<std::int64_t>(v));
    bad(std::string(what) + " out of the 16-bit range");
  }
  // A count of items of at least one byte each: no more than the bytes left.
  std::uint64_t count(const char* what) {
    const std::uint64_t v = u();
    if (v > in.size() - pos)
      bad(std::string(what) + " " + std::to_string(v) + " beyond the " +
          std::to_string(in.size() - pos) + " bytes left");
    return v;
  }
};

// Token vectors are per pre-order index of the TST: at most its node count.
constexpr std::uint64_t kMaxTokenIndices = 1u << 21;

}  // namespace

std::string_view perf_name(Perf p) {
  switch (p) {
    case Perf::kCfpBid:
      return "cfp";
    case Perf::kBid:
      return "propose";
    case Perf::kRefuseBid:
      return "refuse";
    case Perf::kQueryIf:
      return "query-if";
    case Perf::kConfirm:
      return "confirm";
    case Perf::kDisconfirm:
      return "disconfirm";
    case Perf::kCfp:
      return "cfp";
    case Perf::kPropose:
      return "propose";
    case Perf::kRefuse:
      return "refuse";
    case Perf::kAcceptProposal:
      return "accept-proposal";
    case Perf::kRejectProposal:
      return "reject-proposal";
    case Perf::kActivation:
      return "activation";
    case Perf::kAllocationSucceeded:
      return "allocation-succeeded";
    case Perf::kAllocationFailed:
      return "allocation-failed";
    case Perf::kBackjumpSearch:
      return "backjump-search";
    case Perf::kRequestSchedule:
      return "request-schedule";
    case Perf::kInformSchedule:
      return "inform-schedule";
    case Perf::kRequestBorrow:
      return "request-borrow";
    case Perf::kAgreeBorrow:
      return "agree";
    case Perf::kRefuseBorrow:
      return "refuse-borrow";
    case Perf::kInformJoin:
      return "inform-join";
    case Perf::kInformWithdraw:
      return "inform-withdraw";
    case Perf::kValues:
      return "values";
    case Perf::kCheckReset:
      return "check-reset";
    case Perf::kCheckAck:
      return "check-ack";
    case Perf::kInconsistent:
      return "inconsistent";
    case Perf::kRetract:
      return "retract";
    case Perf::kDisconnect:
      return "disconnect";
    case Perf::kReconnect:
      return "reconnect";
    case Perf::kRemove:
      return "remove";
    case Perf::kChangeAck:
      return "ack";
    case Perf::kInformConstraint:
      return "inform-constraint";
    case Perf::kUnreachable:
      return "unreachable";
    case Perf::kCount:
      break;
  }
  return "?";
}

std::string_view perf_category(Perf p) {
  if (p <= Perf::kRefuseBid) return "auction";
  if (p < Perf::kValues) return "delegation";
  return "constraint";
}

std::vector<std::uint8_t> encode(const Msg& m) {
  Writer w;
  w.u(static_cast<std::uint8_t>(m.perf));
  w.u(m.sub);
  w.u(m.conv);
  w.s(m.node);
  w.s(m.a);
  w.s(m.b);
  w.s(m.value);
  w.u(m.ints.size());
  for (std::int64_t v : m.ints) w.s(v);
  w.u(m.blob.size());
  for (char c : m.blob) w.out.push_back(static_cast<std::uint8_t>(c));
  w.u(m.has_token ? 1 : 0);
  if (m.has_token) {
    const Token& t = m.token;
    w.u(t.next_check);
    w.u((t.dirty ? 1U : 0U) | (t.pruned ? 2U : 0U) | (t.limit ? 4U : 0U) |
        (t.unreachable.empty() ? 0U : 8U) | (t.round == 0 ? 0U : 16U) |
        (t.restore == 0 ? 0U : 32U));
    if (t.round != 0) w.u(t.round);
    if (t.restore != 0) w.u(t.restore);
    w.u(t.owner.size());
    // Sparse: only allocated indices (index delta, owner, disconnected).
    std::size_t count = 0;
    for (auto o : t.owner) count += o >= 0 ? 1 : 0;
    w.u(count);
    std::int64_t last = -1;
    for (std::size_t i = 0; i < t.owner.size(); ++i) {
      if (t.owner[i] < 0) continue;
      w.u(static_cast<std::uint64_t>(static_cast<std::int64_t>(i) - last));
      last = static_cast<std::int64_t>(i);
      w.u(static_cast<std::uint64_t>(t.owner[i]) * 2 + (t.disc.size() > i && t.disc[i] ? 1 : 0));
    }
    w.u(t.team.size());
    for (auto p : t.team) w.u(static_cast<std::uint64_t>(p));
    std::size_t hints = 0;
    for (auto h : t.hint_pid) hints += h >= 0 ? 1 : 0;
    w.u(hints);
    last = -1;
    for (std::size_t i = 0; i < t.hint_pid.size(); ++i) {
      if (t.hint_pid[i] < 0) continue;
      w.u(static_cast<std::uint64_t>(static_cast<std::int64_t>(i) - last));
      last = static_cast<std::int64_t>(i);
      w.u(static_cast<std::uint64_t>(t.hint_pid[i]));
      w.u(static_cast<std::uint64_t>(t.hint_pos[i]));
    }
    if (!t.unreachable.empty()) {
      w.u(t.unreachable.size());
      for (auto p : t.unreachable) w.u(static_cast<std::uint64_t>(p));
    }
  }
  return std::move(w.out);
}

Msg decode(const std::vector<std::uint8_t>& bytes) {
  Reader r{bytes};
  Msg m;
  m.perf =
      static_cast<Perf>(r.at_most(static_cast<std::uint64_t>(Perf::kCount) - 1, "performative"));
  m.sub = static_cast<std::uint8_t>(r.at_most(0xff, "qualifier"));
  m.conv = static_cast<std::uint32_t>(r.at_most(0xffffffffu, "conversation id"));
  m.node = r.s32("node index");
  m.a = r.s32("argument a");
  m.b = r.s32("argument b");
  m.value = r.s();
  m.ints.resize(r.count("payload length"));
  for (auto& v : m.ints) v = r.s();
  m.blob.resize(r.count("text length"));
  for (auto& c : m.blob) c = static_cast<char>(bytes[r.pos++]);
  m.has_token = r.at_most(1, "token flag") != 0;
  if (m.has_token) {
    Token& t = m.token;
    t.next_check = static_cast<std::uint32_t>(r.at_most(0xffffffffu, "next check id"));
    const auto flags = r.at_most(63, "token flags");
    t.dirty = (flags & 1U) != 0;
    t.pruned = (flags & 2U) != 0;
    t.limit = (flags & 4U) != 0;
    if ((flags & 16U) != 0) t.round = static_cast<std::uint32_t>(r.at_most(0xffffffffu, "round"));
    if ((flags & 32U) != 0)
      t.restore = static_cast<std::uint32_t>(r.at_most(0xffffffffu, "restored check id"));
    const auto n = r.at_most(kMaxTokenIndices, "token size");
    t.owner.assign(n, -1);
    t.disc.assign(n, 0);
    const auto count = r.at_most(n, "allocated entries");
    std::uint64_t next = 0;  // smallest index the next entry may have
    for (std::uint64_t k = 0; k < count; ++k) {
      const std::uint64_t delta = r.u();
      if (delta == 0 && k > 0) r.bad("token entries out of order");
      const std::uint64_t idx = (k == 0 ? delta - 1 : next - 1 + delta);
      if (delta > n || idx >= n) r.bad("token entry index out of range");
      next = idx + 1;
      const auto v = r.at_most(2 * 0x7fffu + 1, "owner");
      t.owner[idx] = static_cast<std::int16_t>(v / 2);
      t.disc[idx] = static_cast<std::uint8_t>(v % 2);
    }
    t.team.resize(r.count("team size"));
    for (auto& p : t.team) p = r.s16("team member");
    t.hint_pid.assign(n, -1);
    t.hint_pos.assign(n, -1);
    const auto hints = r.at_most(n, "hints");
    next = 0;
    for (std::uint64_t k = 0; k < hints; ++k) {
      const std::uint64_t delta = r.u();
      if (delta == 0 && k > 0) r.bad("token hints out of order");
      const std::uint64_t idx = (k == 0 ? delta - 1 : next - 1 + delta);
      if (delta > n || idx >= n) r.bad("token hint index out of range");
      next = idx + 1;
      t.hint_pid[idx] = r.s16("hint platform");
      t.hint_pos[idx] = r.s16("hint position");
    }
    if ((flags & 8U) != 0) {
      t.unreachable.resize(r.count("unreachable platforms"));
      for (auto& p : t.unreachable) p = r.s16("unreachable platform");
    }
  }
  if (r.pos != bytes.size())
    r.bad(std::to_string(bytes.size() - r.pos) + " bytes after the end of the message");
  return m;
}

}  // namespace tstsim::delegation::wire
