// PLACEHOLDER: removed when tests/common gets its first real source.
namespace procspace {}
