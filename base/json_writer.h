// A minimal streaming JSON writer (objects, arrays, strings, numbers) for --json outputs and
// --report files. Keys and values are escaped; output is compact with newlines between top-level
// members for readability.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace p25 {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& k);
  JsonWriter& String(const std::string& v);
  JsonWriter& Int(int64_t v);
  JsonWriter& Uint(uint64_t v);
  JsonWriter& Double(double v);
  JsonWriter& Bool(bool v);
  JsonWriter& Null();
  // Key(k) followed by a value.
  JsonWriter& Field(const std::string& k, const std::string& v) { return Key(k).String(v); }
  JsonWriter& Field(const std::string& k, const char* v) { return Key(k).String(v); }
  JsonWriter& Field(const std::string& k, int64_t v) { return Key(k).Int(v); }
  JsonWriter& Field(const std::string& k, uint64_t v) { return Key(k).Uint(v); }
  JsonWriter& Field(const std::string& k, int v) { return Key(k).Int(v); }
  JsonWriter& Field(const std::string& k, double v) { return Key(k).Double(v); }
  JsonWriter& Field(const std::string& k, bool v) { return Key(k).Bool(v); }

  const std::string& str() const { return out_; }
  static std::string Escape(const std::string& s);

 private:
  void Separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no member written yet
  bool after_key_ = false;
};

}  // namespace p25
