#include "core/xml_reader.hpp"

#include <expat.h>
#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <new>

#include "core/input_error.hpp"

namespace afada {

std::optional<std::string_view> XmlElement::get(std::string_view name) const {
  for (const char** a = attributes_; *a != nullptr; a += 2) {
    if (name == a[0]) return std::string_view(a[1]);
  }
  return std::nullopt;
}

namespace {

struct XmlContext {
  XML_Parser parser;
  const std::function<void(const XmlElement&)>& open;
  const std::function<void(std::string_view)>& close;
  std::exception_ptr error;  // thrown by a callback: kept until expat has returned (it is C)
};

void XMLCALL on_open(void* data, const XML_Char* name, const XML_Char** attributes) {
  auto* c = static_cast<XmlContext*>(data);
  try {
    c->open(XmlElement(name, attributes, static_cast<int>(XML_GetCurrentLineNumber(c->parser))));
  } catch (...) {
    c->error = std::current_exception();
    XML_StopParser(c->parser, XML_FALSE);
  }
}

void XMLCALL on_close(void* data, const XML_Char* name) {
  auto* c = static_cast<XmlContext*>(data);
  if (!c->close) return;
  try {
    c->close(name);
  } catch (...) {
    c->error = std::current_exception();
    XML_StopParser(c->parser, XML_FALSE);
  }
}

}  // namespace

void read_xml(const std::string& xml, const std::string& source, const std::function<void(const XmlElement&)>& open,
              const std::function<void(std::string_view)>& close) {
  XML_Parser parser = XML_ParserCreate(nullptr);
  if (parser == nullptr) throw std::bad_alloc();
  XmlContext context{parser, open, close, nullptr};
  XML_SetUserData(parser, &context);
  XML_SetElementHandler(parser, on_open, on_close);
  constexpr std::size_t kChunk = 1U << 28U;
  XML_Status status = XML_STATUS_OK;
  for (std::size_t at = 0; status == XML_STATUS_OK;) {
    const std::size_t n = std::min(kChunk, xml.size() - at);
    const bool last = at + n == xml.size();
    status = XML_Parse(parser, xml.data() + at, static_cast<int>(n), last ? XML_TRUE : XML_FALSE);
    at += n;
    if (last) break;
  }
  const int line = static_cast<int>(XML_GetCurrentLineNumber(parser));
  const XML_Error code = XML_GetErrorCode(parser);
  XML_ParserFree(parser);
  if (context.error) std::rethrow_exception(context.error);
  if (status != XML_STATUS_OK) {
    const char* message = XML_ErrorString(code);  // nullptr for XML_ERROR_NONE
    throw InputError(source, line, fmt::format("not well-formed XML: {}", message != nullptr ? message : "?"));
  }
}

}  // namespace afada
