// The firmware's table-driven LCM records give lcm-gen's bytes: every record
// the firmware sends, with random field values and strings, against the
// lcm-gen C encoder of its type; and a buffer too short is refused by both.
#include "aa/fw/lcm_record.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace aa::fw {
namespace {

// Every byte of the struct random, then its strings pointed at text.
template <typename Message>
Message random_message(std::mt19937& rng, std::vector<std::string>& texts) {
  Message m;
  auto* bytes = reinterpret_cast<unsigned char*>(&m);
  for (std::size_t i = 0; i < sizeof m; ++i) bytes[i] = static_cast<unsigned char>(rng());
  for (const LcmField& f : LcmRecord<Message>::kFields) {
    if (f.size != 0) continue;
    std::string text;
    const auto length = static_cast<std::size_t>(rng() % 100);
    for (std::size_t i = 0; i < length; ++i) text += static_cast<char>(' ' + rng() % 95);
    texts.push_back(text);
    char* p = texts.back().data();
    std::memcpy(bytes + f.offset, &p, sizeof p);
  }
  return m;
}

template <typename Message, typename Encode>
void check_record(Encode lcm_gen_encode, const char* name) {
  std::mt19937 rng(13);
  for (int run = 0; run < 200; ++run) {
    std::vector<std::string> texts;
    texts.reserve(8);
    const Message m = random_message<Message>(rng, texts);
    std::vector<uint8_t> ours(512), theirs(512);
    const int n_ours = lcm_encode(ours.data(), static_cast<int>(ours.size()), m);
    const int n_theirs = lcm_gen_encode(theirs.data(), 0, static_cast<int>(theirs.size()), &m);
    ASSERT_GT(n_theirs, 0) << name;
    ASSERT_EQ(n_ours, n_theirs) << name << " run " << run;
    ASSERT_EQ(ours, theirs) << name << " run " << run;
    // One byte short: both refuse.
    EXPECT_LT(lcm_encode(ours.data(), n_theirs - 1, m), 0) << name;
    EXPECT_LT(lcm_gen_encode(theirs.data(), 0, n_theirs - 1, &m), 0) << name;
  }
}

TEST(LcmRecord, EveryRecordIsLcmGensBytes) {
  check_record<aamsg_command_ack_t>(aamsg_command_ack_t_encode, "command_ack_t");
  check_record<aamsg_align_event_t>(aamsg_align_event_t_encode, "align_event_t");
  check_record<aamsg_fault_event_t>(aamsg_fault_event_t_encode, "fault_event_t");
  check_record<aamsg_fault_status_t>(aamsg_fault_status_t_encode, "fault_status_t");
  check_record<aamsg_align_status_t>(aamsg_align_status_t_encode, "align_status_t");
  check_record<aamsg_servo_status_t>(aamsg_servo_status_t_encode, "servo_status_t");
}

// The tables list every field: their encoded size is lcm-gen's for a record
// whose strings are empty.
TEST(LcmRecord, TablesCoverEveryField) {
  aamsg_servo_status_t s{};
  EXPECT_EQ(lcm_encode(std::vector<uint8_t>(512).data(), 512, s), aamsg_servo_status_t_encoded_size(&s));
  aamsg_fault_status_t f{};
  EXPECT_EQ(lcm_encode(std::vector<uint8_t>(512).data(), 512, f), aamsg_fault_status_t_encoded_size(&f));
  aamsg_align_status_t a{};
  EXPECT_EQ(lcm_encode(std::vector<uint8_t>(512).data(), 512, a), aamsg_align_status_t_encoded_size(&a));
}

}  // namespace
}  // namespace aa::fw
