#include "index/factory.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::index {
namespace {

TEST(Factory, KnownDescriptions) {
  EXPECT_EQ(make_index("Flat", 8)->description(), "Flat");
  EXPECT_EQ(make_index(" Flat ", 8)->description(), "Flat");
  EXPECT_EQ(make_index("Flat,fp32", 8)->description(), "Flat");
  EXPECT_EQ(make_index("Flat, fp16", 8)->description(), "Flat,fp16");
  EXPECT_EQ(make_index("Flat,int8", 8)->description(), "Flat,int8");
  EXPECT_EQ(parse_flat_storage("Flat,int8"), Storage::kI8);
  EXPECT_EQ(make_index("HNSW32", 8)->description(), "HNSW32,ef=64,efC=200");
  EXPECT_EQ(make_index("HNSW16,ef=128", 8)->description(), "HNSW16,ef=128,efC=200");
  EXPECT_EQ(make_index("HNSW16, efC=100 ,ef=40", 8)->description(), "HNSW16,ef=40,efC=100");
  const auto p = parse_hnsw_description("HNSW24,ef=7,efC=9");
  EXPECT_EQ(p.M, 24);
  EXPECT_EQ(p.ef_search, 7);
  EXPECT_EQ(p.ef_construction, 9);
  EXPECT_EQ(make_index("HNSW8", 5)->dim(), 5u);
}

TEST(Factory, UnknownOrMalformedDescriptionsAreRefused) {
  for (const char* bad : {"", "flat", "IVF100", "HNSW", "HNSWx", "HNSW1", "HNSW32,ef", "HNSW32,ef=0",
                          "HNSW32,ef=12x", "HNSW32,foo=3", "Flat,fp16x", "Flat,int4", "Flat,fp16,int8", "Flat,",
                          "HNSW99999"}) {
    try {
      make_index(bad, 8);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << bad;
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(make_index("Flat", 0), Error);
}

}  // namespace
}  // namespace clasp::index
