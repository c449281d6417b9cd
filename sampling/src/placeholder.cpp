// PLACEHOLDER: removed when sampling/ gets its first real source.
namespace procspace {}
