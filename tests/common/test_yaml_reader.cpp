#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "common/file_io.hpp"
#include "common/output_error.hpp"
#include "common/yaml_reader.hpp"

namespace quadtrack::common {
namespace {

// The message of the InputError that f throws, or "" when it throws nothing.
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(YamlReader, ReadsScalarsVectorsAndNestedMaps) {
  YamlMap root = parseYamlDocument("a: 1.5\nb: -3\nc: [1, 2, 3e2]\nd: {e: true, f: hello}\ng: +2\n", "t.yaml");
  EXPECT_DOUBLE_EQ(root.required("a").asDouble(), 1.5);
  EXPECT_EQ(root.required("b").asInt64(), -3);
  EXPECT_EQ(root.required("c").asVector3(), Eigen::Vector3d(1, 2, 300));
  YamlMap d = root.required("d").asMap();
  EXPECT_TRUE(d.required("e").asBool());
  EXPECT_EQ(d.required("f").asString(), "hello");
  EXPECT_FALSE(d.optional("missing").has_value());
  d.finish();
  EXPECT_DOUBLE_EQ(root.required("g").asDouble(), 2.0);
  root.finish();
}

TEST(YamlReader, ErrorsNameFileLineAndKeyPath) {
  YamlMap root = parseYamlDocument("a: 1\nb:\n  c: [1, x, 3]\n", "cfg.yaml");
  YamlMap b = root.required("b").asMap();
  const std::string message = errorOf([&] { b.required("c").asVector3(); });
  EXPECT_NE(message.find("cfg.yaml:3"), std::string::npos) << message;
  EXPECT_NE(message.find("b.c[1]"), std::string::npos) << message;
  EXPECT_NE(message.find("expected a number"), std::string::npos) << message;
}

TEST(YamlReader, MissingAndUnknownKeys) {
  YamlMap root = parseYamlDocument("a: 1\nzzz: 2\n", "m.yaml");
  const std::string missing = errorOf([&] { root.required("b"); });
  EXPECT_NE(missing.find("missing required key 'b'"), std::string::npos) << missing;
  root.required("a");
  const std::string unknown = errorOf([&] { root.finish(); });
  EXPECT_NE(unknown.find("m.yaml:2"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown key 'zzz'"), std::string::npos) << unknown;
}

TEST(YamlReader, RejectsNonFiniteHugeQuotedAndWrongTypes) {
  YamlMap root = parseYamlDocument(
      "nan: .nan\ninf: -.inf\nhuge: 1e999\nquoted: \"1.0\"\nseq: [1, 2]\nmap: {a: 1}\nint: 1.5\nbig: 99999999999999999999\n"
      "boolean: yes\n",
      "bad.yaml");
  EXPECT_NE(errorOf([&] { root.required("nan").asDouble(); }).find("finite"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("inf").asDouble(); }).find("finite"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("huge").asDouble(); }).find("out of range"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("quoted").asDouble(); }).find("expected a number"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("seq").asVector3(); }).find("3 numbers"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("map").asDouble(); }).find("a mapping"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("int").asInt64(); }).find("whole number"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("big").asInt64(); }).find("out of range"), std::string::npos);
  EXPECT_NE(errorOf([&] { root.required("boolean").asBool(); }).find("true or false"), std::string::npos);
}

TEST(YamlReader, AcceptsDirectivesAndDocumentMarkers) {
  for (const char* text : {"%YAML 1.2\n---\na: 1\n", "---\na: 1\n", "a: 1\n...\n", "a: 1\n... # end\n"}) {
    YamlMap root = parseYamlDocument(text, "markers.yaml");
    EXPECT_EQ(root.required("a").asInt64(), 1) << text;
  }
  EXPECT_THROW(parseYamlDocument("a: 1\n...\nb: 2\n", "after_end.yaml"), InputError);
  YamlMap signs = parseYamlDocument("a: +-1\nb: +-2.5\nc: +3\n", "signs.yaml");
  EXPECT_THROW(signs.required("a").asInt64(), InputError);
  EXPECT_THROW(signs.required("b").asDouble(), InputError);
  EXPECT_EQ(signs.required("c").asInt64(), 3);
}

TEST(YamlReader, RejectsDuplicateKeys) {
  YamlMap root = parseYamlDocument("a: 1\na: 2\n", "dup.yaml");
  EXPECT_NE(errorOf([&] { root.required("a"); }).find("given twice"), std::string::npos);
}

TEST(YamlReader, RejectsHostileDocuments) {
  const std::string cases[] = {
      "",                                // empty
      "# only a comment\n",              // empty after comments
      "just a string",                   // not a mapping
      "[1, 2]",                          // not a mapping
      "a: [1, 2\n",                      // unterminated flow sequence
      "a: 1\n---\nb: 2\n",               // two documents
      std::string("a: 1\0b", 6),         // NUL byte
      std::string(100, '[') + std::string(100, ']'),  // deep flow nesting
      std::string(200, ' ') + "a: 1\n",  // deep indentation
      std::string("\xff\xfe\x00\x01garbage", 11),
  };
  for (const std::string& text : cases) {
    EXPECT_THROW(parseYamlDocument(text, "hostile.yaml"), InputError) << text.substr(0, 40);
  }
  std::string deep;
  for (int i = 0; i < 100; ++i) deep += std::string(static_cast<std::size_t>(2 * i), ' ') + "k:\n";
  EXPECT_NE(errorOf([&] { parseYamlDocument(deep, "deep.yaml"); }).find("nesting deeper"), std::string::npos);
  YamlParseLimits small;
  small.max_bytes = 8;
  EXPECT_NE(errorOf([&] { parseYamlDocument("a: 123456789\n", "big.yaml", small); }).find("bytes"), std::string::npos);
}

TEST(ReadFile, NamesTheFileAndRefusesWhatIsNotARegularFile) {
  const std::string missing = errorOf([] { readFile("/nonexistent/quadtrack.yaml", 1024); });
  EXPECT_NE(missing.find("/nonexistent/quadtrack.yaml"), std::string::npos) << missing;
  EXPECT_NE(errorOf([] { readFile("/dev/zero", 1024); }).find("not a regular file"), std::string::npos);
  EXPECT_NE(errorOf([] { readFile("/tmp", 1024); }).find("not a regular file"), std::string::npos);
  const std::string path = ::testing::TempDir() + "quadtrack_read_file.txt";
  writeFileAtomic(path, "0123456789");
  EXPECT_EQ(readFile(path, 10), "0123456789");
  EXPECT_NE(errorOf([&] { readFile(path, 9); }).find("more than the 9"), std::string::npos);
  writeFileAtomic(path, "new");
  EXPECT_EQ(readFile(path, 10), "new");
  std::remove(path.c_str());
  try {
    writeFileAtomic("/nonexistent/folder/out.json", "x");
    ADD_FAILURE() << "no error for a missing folder";
  } catch (const OutputError& error) {
    EXPECT_EQ(error.path(), "/nonexistent/folder/out.json");
    EXPECT_NE(std::string(error.what()).find("No such file or directory"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace quadtrack::common
